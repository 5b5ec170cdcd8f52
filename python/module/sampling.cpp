// The paper's sampled estimator and its policy gradient.
#include "common.hpp"

namespace apx::python {

void bind_sampling(py::module_& mod) {
  mod.def(
      "sample",
      [](const Model& m, const Policy& p, int horizon, int samples, std::uint64_t seed, int threads, bool gradient,
         const std::string& log_base) {
        checked("sample", {{"log_base", log_base}},
                {{"samples", samples}, {"seed", static_cast<double>(seed)}, {"threads", threads}});
        SamplerOptions o;
        o.horizon = horizon;
        o.samples = samples;
        o.seed = seed;
        o.threads = threads;
        o.gradient = gradient;
        o.log2 = log2_of(log_base);
        SampledEstimate e = without_gil([&] { return sample_estimate(m, p, o); });
        py::dict d;
        d["samples"] = e.samples;
        d["entropy"] = e.entropy;
        d["entropy_se"] = e.entropy_se;
        d["gradient"] = e.gradient;
        d["gradient_se"] = e.gradient_se;
        return d;
      },
      py::arg("model"), py::arg("policy"), py::arg("horizon"), py::arg("samples") = int_default("sample", "samples"),
      py::arg("seed") = int_default("sample", "seed"), py::arg("threads") = int_default("sample", "threads"),
      py::arg("gradient") = true, py::arg("log_base") = text_default("sample", "log_base"));

  // train: theta in and out as lists of doubles; on_iteration(record dict) with the GIL held
  mod.def(
      "train",
      [](const Model& m, const Policy& structure, std::vector<double> theta, int horizon, int samples, int iterations,
         double step, std::uint64_t seed, int threads, const std::string& gradient, const std::string& log_base,
         const std::function<void(py::dict)>& on_iteration) {
        checked("train", {{"gradient", gradient}, {"log_base", log_base}},
                {{"samples", samples}, {"iterations", iterations}, {"step", step}, {"seed", static_cast<double>(seed)},
                 {"threads", threads}});
        TrainOptions o;
        o.horizon = horizon;
        o.samples = samples;
        o.iterations = iterations;
        o.step = step;
        o.seed = seed;
        o.threads = threads;
        o.log2 = log2_of(log_base);
        o.gradient = gradient == "exact" ? GradientSource::Exact : GradientSource::Sampled;
        if (static_cast<int>(theta.size()) != structure.n_params())
          throw InputError("", "{init}", "the initial logits have " + std::to_string(theta.size()) + " entries, the policy " +
                                             std::to_string(structure.n_params()), "give memory states x actions logits");
        std::vector<TrainRecord> records = without_gil([&] {
          return train_policy(m, structure, theta, o, [&](const TrainRecord& r) {
            if (!on_iteration) return;
            py::gil_scoped_acquire acquire;
            on_iteration(record_dict(r));  // a Python exception here propagates (error_already_set)
          });
        });
        py::list log;
        for (const auto& r : records) log.append(record_dict(r));
        return py::make_tuple(theta, log, logits_policy(structure, theta));
      },
      py::arg("model"), py::arg("structure"), py::arg("theta"), py::arg("horizon"),
      py::arg("samples") = int_default("train", "samples"), py::arg("iterations") = int_default("train", "iterations"),
      py::arg("step") = number_default("train", "step"), py::arg("seed") = int_default("train", "seed"),
      py::arg("threads") = int_default("train", "threads"), py::arg("gradient") = text_default("train", "gradient"),
      py::arg("log_base") = text_default("train", "log_base"), py::arg("on_iteration") = nullptr);
  mod.def("initial_logits_uniform01", &initial_logits_uniform01);
  mod.def("zero_logits_policy", [](const Model& m, int memory) { return zero_logits_policy(m, memory); });
}

}  // namespace apx::python
