// Every bad input gives a one-line error naming the file and the JSON path; nothing crashes.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apx/common/error.hpp"
#include "apx/common/json_input.hpp"
#include "helpers.hpp"

using namespace apx;
using namespace apx::test;

namespace {
const char* kModel = R"({
  "format": "apx-model/1",
  "states": ["a", "b"], "observations": ["0", "1"], "actions": ["x", "y"],
  "initial": {"a": "1/2", "b": "0.5"},
  "transition": {"a": {"a": "9/10", "b": "1/10"}, "b": {"b": 1}},
  "emission": {"a": {"x": {"0": "1"}, "y": {"1": "1"}}, "b": {"x": {"1": "1"}, "y": {"0": 0.25, "1": "3/4"}}}
})";

nlohmann::json base() { return parse_json_text(kModel, "m.json"); }

std::string model_error(const nlohmann::json& j, bool normalize = false) {
  try {
    model_from_json(j, "m.json", LoadOptions{normalize});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string policy_error(const std::string& text) {
  Model m = model_from_json(base(), "m.json");
  try {
    policy_from_json(parse_json_text(text, "p.json"), "p.json", m);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("numbers are read exactly, never through binary floating point", "[inputs]") {
  CHECK(*parse_rational("0.1") == Rational(1, 10));
  CHECK(*parse_rational("1e-3") == Rational(1, 1000));
  CHECK(*parse_rational("-0.5488135039273248") == Rational(-5488135039273248LL, 10000000000000000LL));
  CHECK(*parse_rational("9/10") == Rational(9, 10));
  CHECK(*parse_rational("3") == Rational(3));
  CHECK(*parse_rational("0.25") == Rational(1, 4));  // "025" is decimal, not octal
  CHECK(*parse_rational("010/09") == Rational(10, 9));
  CHECK(*parse_rational("0.0955") == Rational(955, 10000));
  CHECK(*parse_rational("2.5E+2") == Rational(250));
  for (const char* bad : {"abc", "1/0", "nan", "", "1/", "/2", ".", "1e", "--1", "0x10", "inf", "1.2.3"})
    CHECK_FALSE(parse_rational(bad).has_value());
  // a JSON number means the decimal it spells: 0.1 is 1/10, not the double nearest it
  nlohmann::json j = parse_json_text(R"({"x": 0.1, "y": 12345678901234567890123})", "t.json");
  CHECK(rational_at(j.at("x"), "t.json", "/x") == Rational(1, 10));
  CHECK(rational_at(j.at("y"), "t.json", "/y") == Rational(boost::multiprecision::mpz_int("12345678901234567890123")));
  Model m = model_from_json(base(), "m.json");
  CHECK(m.emission[1][1][0] == Rational(1, 4));
}

TEST_CASE("malformed models: each error names the file and the JSON path", "[inputs]") {
  CHECK_THROWS_WITH(parse_json_text("{\"format\": ", "m.json"), Catch::StartsWith("m.json: at /format: not valid JSON"));
  auto j = base();
  j["transition"]["a"]["a"] = "8/10";
  CHECK_THAT(model_error(j), Catch::Contains("m.json: at /transition/a: row sums to 9/10, not exactly 1"));
  j = base();
  j["emission"]["b"]["y"]["0"] = "abc";
  CHECK_THAT(model_error(j), Catch::Contains("at /emission/b/y/0: \"abc\" is not an exact rational"));
  j = base();
  j["emission"]["b"]["y"]["2"] = "0";
  CHECK_THAT(model_error(j), Catch::Contains("at /emission/b/y/2: unknown observation \"2\""));
  j = base();
  j["transition"]["c"] = {{"a", "1"}};
  CHECK_THAT(model_error(j), Catch::Contains("at /transition/c: unknown state \"c\""));
  j = base();
  j["transition"].erase("b");
  CHECK_THAT(model_error(j), Catch::Contains("at /transition/b: state \"b\" has no transition row"));
  j = base();
  j["emission"]["a"].erase("y");
  CHECK_THAT(model_error(j), Catch::Contains("at /emission/a/y: no emission row for action \"y\""));
  j = base();
  j["initial"] = nlohmann::json::object();
  CHECK_THAT(model_error(j), Catch::Contains("at /initial: row sums to 0"));  // empty S0
  j = base();
  j["initial"]["a"] = "-1/2";
  CHECK_THAT(model_error(j), Catch::Contains("at /initial/a: negative probability"));
  j = base();
  j["states"] = {"a", "a"};
  CHECK_THAT(model_error(j), Catch::Contains("at /states/1: duplicate name \"a\""));
  j = base();
  j["actions"] = nlohmann::json::array();
  CHECK_THAT(model_error(j), Catch::Contains("at /actions: must be a non-empty array"));
  j = base();
  j["format"] = "apx-model/2";
  CHECK_THAT(model_error(j), Catch::Contains("at /format"));
  j = base();
  j["transition"]["a"]["a"] = 1.0e400;
  CHECK_THAT(model_error(j), Catch::Contains("at /transition/a"));
}

TEST_CASE("transition_by_action: a general POMDP, read exactly; its errors name the path", "[inputs]") {
  auto general = [] {
    auto j = base();
    j.erase("transition");
    j["transition_by_action"] = {{"x", {{"a", {{"a", "1"}}}, {"b", {{"b", "1"}}}}},
                                 {"y", {{"a", {{"b", "1"}}}, {"b", {{"a", "1/3"}, {"b", "2/3"}}}}}};
    return j;
  };
  Model g = model_from_json(general(), "m.json");
  REQUIRE(g.action_dependent());
  CHECK(g.transition.empty());
  CHECK(g.transition_of(1)[1][0] == Rational(1, 3));
  CHECK(g.transition_of(0)[0][0] == Rational(1));
  // written and read back the same
  const Model back = model_from_json(model_to_json(g), "m.json");
  CHECK(back.transition_by_action == g.transition_by_action);
  // every action the same: the paper's class (one matrix, the fast path)
  auto same = general();
  same["transition_by_action"]["y"] = same["transition_by_action"]["x"];
  const Model p = model_from_json(same, "m.json");
  CHECK_FALSE(p.action_dependent());
  CHECK(p.transition[1][1] == Rational(1));
  CHECK(&p.transition_of(1) == &p.transition);
  auto j = general();
  j["transition"] = base()["transition"];
  CHECK_THAT(model_error(j), Catch::Contains("both \"transition\" and \"transition_by_action\""));
  j = base();
  j.erase("transition");
  CHECK_THAT(model_error(j), Catch::Contains("at /transition: missing \"transition\" (or \"transition_by_action\")"));
  j = general();
  j["transition_by_action"].erase("y");
  CHECK_THAT(model_error(j), Catch::Contains("at /transition_by_action/y: action \"y\" has no transition matrix"));
  j = general();
  j["transition_by_action"]["z"] = j["transition_by_action"]["x"];
  CHECK_THAT(model_error(j), Catch::Contains("at /transition_by_action/z: unknown action \"z\""));
  j = general();
  j["transition_by_action"]["y"]["b"]["b"] = "1/3";
  CHECK_THAT(model_error(j), Catch::Contains("at /transition_by_action/y/b: row sums to 2/3, not exactly 1"));
  j = general();
  j["transition_by_action"]["y"].erase("a");
  CHECK_THAT(model_error(j), Catch::Contains("at /transition_by_action/y/a: state \"a\" has no transition row"));
  j = general();
  j["transition_by_action"] = "x";
  CHECK_THAT(model_error(j), Catch::Contains("at /transition_by_action: must be an object"));
}

TEST_CASE("duplicate keys, numbers as names, syntax errors and huge values name their JSON path", "[inputs]") {
  CHECK_THROWS_WITH(parse_json_text(R"({"a": {"b": 1, "b": 2}})", "d.json"),
                    Catch::StartsWith("d.json: at /a/b: duplicate key \"b\""));
  CHECK_THROWS_WITH(parse_json_text(R"({"a": [{"x": 1}, {"y": 1, "y": 1}]})", "d.json"), Catch::Contains("at /a/1/y: duplicate key"));
  CHECK_THROWS_WITH(parse_json_text(R"({"a": {"b": [1, 2, }})", "d.json"), Catch::Contains("d.json: at /a/b/2: not valid JSON"));
  CHECK_THROWS_WITH(parse_json_text(R"({"x": 1e999999})", "d.json"), Catch::Contains("at /x: not valid JSON"));
  auto j = base();
  j["states"] = parse_json_text(R"(["a", 3])", "m.json");
  CHECK_THAT(model_error(j), Catch::Contains("at /states/1: a name must be a string, found a number"));
  j = base();
  j["initial"]["a"] = std::string(300000, '1');  // about 997000 bits, over kMaxRationalBits
  std::string e = model_error(j);
  CHECK_THAT(e, Catch::Contains("at /initial/a") && Catch::Contains("too large to handle exactly"));
  CHECK(e.size() < 400);  // the value is excerpted, not echoed
  j = base();
  j["initial"]["a"] = "5e-10000";
  e = model_error(j);
  CHECK_THAT(e, Catch::Contains("at /initial: row sums to"));
  CHECK(e.size() < 400);
  CHECK_FALSE(parse_rational("1e-999999").has_value());
  RationalError why = RationalError::None;
  parse_rational("1e-999999", &why);
  CHECK(why == RationalError::TooLarge);
  parse_rational("1e-x", &why);
  CHECK(why == RationalError::Syntax);
  CHECK(*parse_rational("1e-3000") == Rational(1, boost::multiprecision::mpz_int("1" + std::string(3000, '0'))));
  // every value accepted prints as a text accepted again (found by fuzzing: 1e100000 printed 100001
  // digits, over the old 100000-character limit, so apx could not read back what it wrote)
  const std::string big_fraction = std::string(240000, '7') + "/" + std::string(240000, '3') + "1";
  for (const std::string& t : {std::string("1e100000"), std::string("1e-100000"), "0." + std::string(99000, '9') + "e-1000",
                               big_fraction}) {
    INFO(t.substr(0, 20));
    auto q = parse_rational(t);
    REQUIRE(q.has_value());
    CHECK(parse_rational(q->str()) == q);
  }
}

TEST_CASE("rows are never silently renormalised; --normalize rescales with a warning", "[inputs]") {
  auto j = base();
  j["transition"]["a"] = {{"a", "9/10"}, {"b", "2/10"}};
  CHECK_THAT(model_error(j), Catch::Contains("row sums to 11/10") && Catch::Contains("pass normalize"));
  Model m = model_from_json(j, "m.json", LoadOptions{true});
  CHECK(m.transition[0][0] == Rational(9, 11));
  CHECK(m.transition[0][1] == Rational(2, 11));
}

TEST_CASE("malformed policies: each error names the file and the JSON path", "[inputs]") {
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": 1, "rows": [{"history": ["0", "1"], "values": {}}]})"),
             Catch::Contains("p.json: at /rows/0/history: history of length 2 is longer than memory K=1"));
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": 1, "rows": [{"history": ["7"], "values": {}}]})"),
             Catch::Contains("at /rows/0/history/0: unknown observation \"7\""));
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": 0, "rows": [{"history": [], "values": {"z": "1"}}]})"),
             Catch::Contains("at /rows/0/values/z: unknown action \"z\""));
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": 0, "rows": [{"history": [], "values": {"x": "1/2"}}]})"),
             Catch::Contains("at /rows/0/values: probabilities sum to 1/2, not exactly 1"));
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": -1})"), Catch::Contains("at /memory"));
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": "1/2"})"), Catch::Contains("at /memory"));
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": 0, "parameterization": "odds"})"),
             Catch::Contains("at /parameterization: unknown parameterization"));
  CHECK_THAT(policy_error(R"({"format": "apx-policy/1", "memory": 0, "rows": [{"history": [], "values": {"x": "nan"}}]})"),
             Catch::Contains("at /rows/0/values/x"));
  {
    Model m2 = model_from_json(base(), "m.json");
    CHECK_THROWS_WITH(policy_from_json(parse_json_text(R"({"format": "apx-policy/1", "memory": 40})", "p.json"), "p.json", m2),
                      Catch::Contains("p.json: at /memory") && Catch::Contains("memory K=15 fits"));
  }
  // defaults: a missing row is uniform, a missing logit is 0
  Model m = model_from_json(base(), "m.json");
  Policy p = policy_from_json(parse_json_text(R"({"format": "apx-policy/1", "memory": 1, "parameterization": "logits",
      "rows": [{"history": ["1"], "values": {"x": "2"}}]})", "p.json"), "p.json", m);
  CHECK(p.values[0] == std::vector<Rational>{0, 0});
  CHECK(p.values[2] == std::vector<Rational>{2, 0});
}

TEST_CASE("negative horizon and oversized work are refused before running", "[inputs]") {
  Model m = model_from_json(base(), "m.json");
  Policy p = empty_policy(m, 1);
  p.values.assign(p.n_memory(), {Rational(1, 2), Rational(1, 2)});
  CHECK_THROWS_AS(evaluate(m, p, options(-1, Arithmetic::Exact, Mode::Tree)), InputError);
  EngineOptions o = options(30, Arithmetic::Exact, Mode::Tree);
  o.max_work = 1e6;
  CHECK_THROWS_WITH(evaluate(m, p, o), Catch::Contains("horizon") && Catch::Contains("fits"));
  o.mode = Mode::Merged;
  o.horizon = 12;
  o.max_work = 50;
  CHECK_THROWS_AS(evaluate(m, p, o), WorkRefused);
}

TEST_CASE("library errors name options in the library's terms; render_options maps them for a front end", "[inputs]") {
  // the library's reading
  CHECK(library_terms("over {max_work} 5; or {mode bounds}") == "over max_work 5; or mode = bounds");
  // a front end's reading (the CLI's rule: dashes and a leading --)
  auto flags = [](const std::string& raw) {
    return render_options(raw, [](const std::string& name, const std::string& value) {
      std::string f = "--" + name;
      for (auto& c : f) c = c == '_' ? '-' : c;
      return value.empty() ? f : f + " " + value;
    });
  };
  CHECK(flags("raise {max_work}, or use {mode merged}") == "raise --max-work, or use --mode merged");
  // what is not a reference stays as it is: JSON in messages, doubled braces, unclosed braces
  CHECK(flags("give {\"rows\": [...]}") == "give {\"rows\": [...]}");
  CHECK(flags("a {{max_work} b") == "a {max_work} b");
  CHECK(flags("{Max} {1x} {max_work") == "{Max} {1x} {max_work");
  // a file name with braces is escaped, so it is never read as an option
  InputError e("{max_work}.json", "/rows", "bad");
  CHECK(std::string(e.what()) == "{max_work}.json: at /rows: bad");
  CHECK(flags(e.raw()) == "{max_work}.json: at /rows: bad");
  // an engine refusal: the library names its option, not a flag
  Model m = model_from_json(base(), "m.json");
  Policy p = empty_policy(m, 0);
  p.param = Parameterization::Probabilities;
  p.values.assign(1, std::vector<Rational>(m.n_actions(), Rational(1, m.n_actions())));
  EngineOptions o;
  o.horizon = 2;
  o.prune_mass = 2;
  try {
    evaluate(m, p, o);
    FAIL("accepted prune_mass 2");
  } catch (const InputError& err) {
    CHECK(std::string(err.what()).find("option prune_mass: must be in [0, 1)") != std::string::npos);
    CHECK(std::string(err.what()).find("--") == std::string::npos);
    CHECK(flags(err.raw()).find("option --prune-mass: must be in [0, 1)") != std::string::npos);
  }
}
