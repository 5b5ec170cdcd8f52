// The embedded models whose H has a closed form (derived in each model file's description).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apx/common/json_input.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

TEST_CASE("closed-form models: H in bits and the sequence count, every mode", "[closed-form]") {
  nlohmann::json forms = read_json_file(model_path("closed-forms.json"));
  int checked = 0;
  for (auto it = forms.begin(); it != forms.end(); ++it) {
    Model m = load_model(model_path(it.key()));
    Policy p = load_policy(model_path(it.value().at("policy").get<std::string>()), m);
    for (auto v = it.value().at("values_bits").begin(); v != it.value().at("values_bits").end(); ++v) {
      int T = std::stoi(v.key());
      Rational ref = *parse_rational(v.value().get<std::string>());
      for (Mode mode : {Mode::Tree, Mode::Merged}) {
        EngineResult r = evaluate(m, p, options(T, Arithmetic::Exact, mode));
        INFO(it.key() << " T=" << T << " mode=" << (mode == Mode::Tree ? "tree" : "merged") << " H in [" << r.entropy.lower
                      << ", " << r.entropy.upper << "], closed form " << v.value().get<std::string>());
        // the closed-form values are printed to 40 digits
        CHECK(encloses(r.entropy, ref, Rational(1, boost::multiprecision::mpz_int("1000000000000000000000000000000000000"))));
        CHECK(r.entropy.width() < 1e-25);
        if (it.value().contains("sequences"))
          CHECK(r.sequences == literal_text(it.value().at("sequences").at(v.key())));
        ++checked;
      }
    }
  }
  CHECK(checked >= 40);
}

TEST_CASE("two-sensors: the closed-form gradient", "[closed-form]") {
  nlohmann::json forms = read_json_file(model_path("closed-forms.json"));
  const auto& g = forms.at("two-sensors.json").at("gradient_bits");
  Model m = load_model(model_path("two-sensors.json"));
  Policy p = load_policy(model_path("two-sensors-policy.json"), m);
  Rational slack(1, boost::multiprecision::mpz_int("1000000000000000000000000000000000000"));
  for (auto v = g.begin(); v != g.end(); ++v) {
    int T = std::stoi(v.key());
    EngineResult r = evaluate(m, p, options(T, Arithmetic::Exact, Mode::Merged));
    for (const auto& entry : v.value()) {
      int act = m.index_of_action(entry.at("action").get<std::string>());
      REQUIRE(act >= 0);
      Rational ref = *parse_rational(entry.at("value").get<std::string>());
      INFO("T=" << T << " dH/dtheta[" << entry.at("action") << "] in [" << r.gradient[act].lower << ", "
                << r.gradient[act].upper << "] vs " << entry.at("value"));
      CHECK(encloses(r.gradient[act], ref, slack));
    }
  }
}

TEST_CASE("Proposition 1's HMM: one bit at T=0, certainty from T=1", "[closed-form]") {
  Model m = load_model(model_path("prop1.json"));
  Policy p = load_policy(model_path("prop1-policy.json"), m);
  EngineResult r0 = evaluate(m, p, options(0, Arithmetic::Exact, Mode::Merged));
  CHECK(encloses(r0.entropy, Rational(1)));
  CHECK(r0.entropy.width() < 1e-30);
  for (int T = 1; T <= 3; ++T) {
    EngineResult r = evaluate(m, p, options(T, Arithmetic::Exact, Mode::Tree));
    CHECK(r.entropy.lower == "0");
    CHECK(r.entropy.upper == "0");
  }
}
