// The CLI's side of the shared option table (apx/common/options.hpp): each option's flag, help, check
// and default come from the table.
#include "apx/common/options.hpp"

#include "cli.hpp"

namespace apx::cli {

namespace {
template <class T>
CLI::Option* add_from_table(CLI::App* cmd, const std::string& command, const std::string& name, T& value) {
  const options::Spec& s = options::find(command, name);
  const std::string flag = s.flag.empty() ? s.cli_flag() : s.flag;
  if constexpr (std::is_same_v<T, bool>) {
    if (s.kind != options::Kind::Flag) throw std::logic_error("options: " + name + " is not a flag");
    value = false;
    return cmd->add_flag(flag, value, s.help);
  } else {
    if constexpr (std::is_same_v<T, std::string>)
      value = s.fallback;
    else if constexpr (std::is_floating_point_v<T>)
      value = options::default_number(command, name);
    else
      value = static_cast<T>(std::stoull(s.fallback));
    return cmd->add_option(flag, value, s.help)
        ->check(CLI::Validator([&s](std::string& text) { return options::problem(s, text); }, s.range_text()));
  }
}
}  // namespace

CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, int& value) {
  return add_from_table(cmd, command, name, value);
}
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, std::uint64_t& value) {
  return add_from_table(cmd, command, name, value);
}
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, double& value) {
  return add_from_table(cmd, command, name, value);
}
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, std::string& value) {
  return add_from_table(cmd, command, name, value);
}
CLI::Option* add_table_option(CLI::App* cmd, const std::string& command, const std::string& name, bool& value) {
  return add_from_table(cmd, command, name, value);
}

}  // namespace apx::cli
