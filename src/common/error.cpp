#include "apx/common/error.hpp"

#include <iostream>
#include <mutex>
#include <sstream>

namespace apx {

namespace {
bool name_char(char c, bool first) { return (c >= 'a' && c <= 'z') || (!first && ((c >= '0' && c <= '9') || c == '_')); }
}  // namespace

std::string render_options(const std::string& text,
                           const std::function<std::string(const std::string&, const std::string&)>& name_of) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '{') {
      out += text[i];
      continue;
    }
    if (i + 1 < text.size() && text[i + 1] == '{') {  // "{{": a literal brace
      out += '{';
      ++i;
      continue;
    }
    std::size_t k = i + 1;
    while (k < text.size() && name_char(text[k], k == i + 1)) ++k;
    const std::size_t name_end = k;
    std::size_t close = text.find('}', k);
    const bool has_name = name_end > i + 1;
    const bool plain = close == name_end;
    const bool with_value = close != std::string::npos && name_end < text.size() && text[name_end] == ' ' &&
                            text.find('{', name_end) > close;
    if (!has_name || close == std::string::npos || !(plain || with_value)) {
      out += '{';
      continue;
    }
    out += name_of(text.substr(i + 1, name_end - i - 1), plain ? "" : text.substr(name_end + 1, close - name_end - 1));
    i = close;
  }
  return out;
}

std::string library_terms(const std::string& text) {
  return render_options(text, [](const std::string& name, const std::string& value) {
    return value.empty() ? name : name + " = " + value;
  });
}

std::string escape_braces(const std::string& text) {
  std::string out;
  for (char c : text) {
    out += c;
    if (c == '{') out += '{';
  }
  return out;
}

namespace {
std::mutex sink_mutex;
std::function<void(const std::string&)>& sink() {
  static std::function<void(const std::string&)> s;
  return s;
}
}  // namespace

void warn(const std::string& text) {
  std::lock_guard<std::mutex> lock(sink_mutex);
  if (sink())
    sink()(text);
  else
    std::cerr << "warning: " << library_terms(text) << "\n";
}

std::string time_limit_message(const std::string& what, int horizon, double seconds, double max_seconds) {
  std::ostringstream msg;
  msg << what << " at horizon " << horizon << " stopped after " << static_cast<long long>(seconds)
      << " s, at {max_seconds} " << max_seconds << "; raise {max_seconds} (0: no limit), or lower the horizon";
  return msg.str();
}

BeliefsOverBudget too_many_beliefs(const std::string& what, int horizon, int step, double count, bool counted, double limit,
                                   const std::string& option, bool per_rank, int fitting) {
  std::ostringstream msg;
  msg << what << " at horizon " << horizon << " holds ";
  if (counted)
    msg << count << " distinct beliefs at step " << step << (per_rank ? " on one MPI rank" : "") << ", over the limit of " << limit
        << " ({" << option << "}" << (per_rank ? ", per rank" : "") << ")";
  else
    msg << "more than " << limit << " distinct beliefs at step " << step;
  msg << "; horizon " << fitting << " fits, or raise {" << option << "}";
  BeliefsOverBudget refused(msg.str());
  refused.fitting = fitting;
  return refused;
}

void set_warning_sink(std::function<void(const std::string& raw)> s) {
  std::lock_guard<std::mutex> lock(sink_mutex);
  sink() = std::move(s);
}

}  // namespace apx
