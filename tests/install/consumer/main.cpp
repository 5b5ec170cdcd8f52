// consumer MODEL POLICY T: H(S0 | Y_{0:T}) through the installed libapx, printed as the
// certified enclosure's two decimal ends and the library's version.
#include <iostream>

#include "apx/engine/engine.hpp"
#include "apx/model/model.hpp"
#include "apx/model/policy.hpp"
#include "apx/version.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: consumer MODEL POLICY T\n";
    return 2;
  }
  const apx::Model m = apx::load_model(argv[1]);
  const apx::Policy p = apx::load_policy(argv[2], m);
  apx::EngineOptions o;
  o.horizon = std::stoi(argv[3]);
  o.gradient = false;
  const apx::EngineResult r = apx::evaluate(m, p, o);
  std::cout << apx::version() << " " << r.arithmetic << " " << r.entropy.lower << " " << r.entropy.upper << "\n";
  return 0;
}
