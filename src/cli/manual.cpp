// `apx man [COMMAND]` and `apx completion bash`: the man pages and the shell completion, written
// from the CLI's own declarations (the same CLI11 objects that print --help), so that they
// cannot drift from it. The build writes them into build/man/ and build/completion/ (CMakeLists.txt),
// and `cmake --install` installs them.
#include <algorithm>
#include <functional>
#include <iostream>
#include <set>
#include <sstream>

#include "apx/common/error.hpp"
#include "apx/common/files.hpp"
#include "apx/version.hpp"
#include "cli.hpp"

namespace apx::cli {
namespace {

// roff: a backslash is \e, a line may not begin with . or ', and - is \- in option names
std::string roff(const std::string& text) {
  std::string out;
  bool line_start = true;
  for (const char c : text) {
    if (line_start && (c == '.' || c == '\'')) out += "\\&";
    if (c == '\\') {
      out += "\\e";
    } else if (c == '-') {
      out += "\\-";
    } else {
      out += c;
    }
    line_start = c == '\n';
  }
  return out;
}

std::vector<const CLI::App*> commands_of(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App* sub) { return !sub->get_group().empty(); });
}

std::vector<const CLI::Option*> options_of(const CLI::App& cmd, bool positional) {
  return cmd.get_options([positional](const CLI::Option* o) { return o->get_positional() == positional; });
}

std::string usage(const CLI::App& cmd, const std::string& path) {
  std::string text = path;
  if (!options_of(cmd, false).empty()) text += " [OPTIONS]";
  for (const CLI::Option* o : options_of(cmd, true)) {
    const std::string name = o->get_name(true, false);
    text += o->get_required() ? " " + name : " [" + name + "]";
  }
  if (!commands_of(cmd).empty()) text += " COMMAND";
  return text;
}

// One command's synopsis, description and options (its subcommands after it, each the same way).
void describe(std::ostream& out, const CLI::App& cmd, const std::string& path, bool top) {
  if (!top) out << ".SS " << roff(path) << "\n";
  out << (top ? ".SH SYNOPSIS\n" : "") << ".B " << roff(usage(cmd, path)) << "\n";
  out << (top ? ".SH DESCRIPTION\n" : ".PP\n") << roff(cmd.get_description()) << "\n";
  const auto positionals = options_of(cmd, true);
  const auto options = options_of(cmd, false);
  if (!positionals.empty() || !options.empty()) out << (top ? ".SH OPTIONS\n" : "");
  for (const auto* group : {&positionals, &options}) {
    for (const CLI::Option* o : *group) {
      out << ".TP\n.B " << roff(o->get_name(false, true));
      const std::string type = o->get_type_name();
      if (!type.empty() && o->get_items_expected_max() != 0) out << " \" " << roff(type) << "\"";
      out << "\n" << roff(o->get_description()) << (o->get_required() ? " (required)" : "") << "\n";
    }
  }
  for (const CLI::App* sub : commands_of(cmd)) describe(out, *sub, path + " " + sub->get_name(), false);
}

// NAME's line: the description up to its first parenthesis, sentence or colon
std::string summary(const std::string& description) {
  std::size_t end = description.size();
  for (const char* stop : {" (", ". ", ": ", "\n"}) end = std::min(end, description.find(stop));
  return description.substr(0, end);
}

}  // namespace

std::string man_page(const CLI::App& root, const std::string& command, const std::string& exit_codes) {
  const CLI::App* cmd = &root;
  std::string title = "apx", path = "apx";
  if (!command.empty()) {
    cmd = nullptr;
    for (const CLI::App* sub : commands_of(root))
      if (sub->get_name() == command) cmd = sub;
    if (!cmd) throw InputError("", "", "no command \"" + command + "\"", "apx man lists them; apx --help too");
    title = "apx-" + command, path = "apx " + command;
  }
  std::ostringstream out;
  out << ".\\\" Written by apx man " << command << " (apx " << version() << ") from the CLI's own help.\n";
  out << ".TH " << roff(title) << " 1 \"\" \"apx " << version() << "\" \"apx manual\"\n";
  out << ".SH NAME\n" << roff(title) << " \\- ";
  const std::string description = cmd->get_description();
  out << roff(command.empty() ? "certified entropy of the initial state for active perception in HMMs"
                              : summary(description))
      << "\n";
  describe(out, *cmd, path, true);
  if (command.empty()) {
    out << ".SH COMMANDS\n";
    for (const CLI::App* sub : commands_of(root))
      out << ".TP\n.BR apx\\-" << roff(sub->get_name()) << " (1)\n" << roff(sub->get_description()) << "\n";
  }
  out << ".SH EXIT STATUS\n" << roff(exit_codes) << "\n";
  out << ".SH SEE ALSO\n";
  std::string sep;
  if (!command.empty()) out << ".BR apx (1)", sep = ",\n";
  for (const CLI::App* sub : commands_of(root))
    if (sub->get_name() != command) out << sep << ".BR apx\\-" << roff(sub->get_name()) << " (1)", sep = ",\n";
  out << "\n";
  return out.str();
}

// Bash: the word before the cursor picks the command (and an import/export format); options
// complete from that command's list, anything else as a file name.
std::string bash_completion(const CLI::App& root) {
  std::ostringstream out;
  out << "# bash completion for apx " << version() << ", written by `apx completion bash` from the CLI's own options\n";
  out << "_apx() {\n  local cur=${COMP_WORDS[COMP_CWORD]} path= i w\n";
  out << "  for ((i = 1; i < COMP_CWORD; i++)); do w=${COMP_WORDS[i]}; [[ $w == -* ]] && continue\n";
  out << "    case \"$path:$w\" in\n";
  std::function<void(const CLI::App&, const std::string&)> paths = [&](const CLI::App& cmd, const std::string& path) {
    for (const CLI::App* sub : commands_of(cmd)) {
      const std::string next = path.empty() ? sub->get_name() : path + "/" + sub->get_name();
      out << "      \"" << path << ":" << sub->get_name() << "\") path=" << next << " ;;\n";
      paths(*sub, next);
    }
  };
  paths(root, "");
  out << "    esac\n  done\n";
  std::function<void(const CLI::App&, const std::string&)> words = [&](const CLI::App& cmd, const std::string& path) {
    std::string options, subs;
    for (const CLI::App* sub : commands_of(cmd)) subs += sub->get_name() + " ";
    for (const CLI::Option* o : options_of(cmd, false)) {
      for (const std::string& n : o->get_lnames()) options += "--" + n + " ";
      for (const std::string& n : o->get_snames()) options += "-" + n + " ";
    }
    out << "    \"" << path << "\") options=\"" << options << "\" subs=\"" << subs << "\" ;;\n";
    for (const CLI::App* sub : commands_of(cmd))
      words(*sub, path.empty() ? sub->get_name() : path + "/" + sub->get_name());
  };
  out << "  local options= subs=\n  case \"$path\" in\n";
  words(root, "");
  out << "  esac\n";
  out << "  if [[ $cur == -* ]]; then COMPREPLY=($(compgen -W \"$options\" -- \"$cur\")); return; fi\n";
  out << "  if [[ -n $subs ]]; then COMPREPLY=($(compgen -W \"$subs\" -- \"$cur\")); return; fi\n";
  out << "  COMPREPLY=($(compgen -f -- \"$cur\"))\n}\ncomplete -o filenames -F _apx apx\n";
  return out.str();
}

void add_manual(CLI::App& app, const std::string& exit_codes) {
  auto command = std::make_shared<std::string>();
  auto folder = std::make_shared<std::string>();
  auto* man = app.add_subcommand("man", "print apx's man page, or COMMAND's, in roff (apx man exact | man -l -)");
  man->add_option("command", *command, "the command (default: apx itself)");
  man->add_option("--write-all", *folder, "write every page instead, as FOLDER/apx.1 and FOLDER/apx-COMMAND.1");
  man->callback([&app, command, folder, exit_codes] {
    if (folder->empty()) {
      std::cout << man_page(app, *command, exit_codes);
      return;
    }
    write_file_whole(*folder + "/apx.1", man_page(app, "", exit_codes), "the man page");
    for (const CLI::App* sub : commands_of(app))
      write_file_whole(*folder + "/apx-" + sub->get_name() + ".1", man_page(app, sub->get_name(), exit_codes),
                       "the man page");
  });
  auto shell = std::make_shared<std::string>();
  auto* completion = app.add_subcommand("completion", "print the shell completion script (bash: source <(apx completion bash))");
  completion->add_option("shell", *shell, "the shell: bash")->required()->check(CLI::IsMember({"bash"}));
  completion->callback([&app, shell] { std::cout << bash_completion(app); });  // shell: the option writes into it
}

}  // namespace apx::cli
