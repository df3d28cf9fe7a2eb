// Fuzzes server::http::match (server/http/router.hpp): input = method, a space, the target.
// Invariants: never crashes; a static file path is relative, has no empty, "." or ".."
// segments and no NUL or backslash; ids are valid.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "server/http/router.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  const std::size_t sp = in.find(' ');
  const std::string_view method = sp == std::string_view::npos ? "GET" : in.substr(0, sp);
  const std::string_view target = sp == std::string_view::npos ? in : in.substr(sp + 1);
  const auto m = server::http::match(method, target);
  if (m.route == server::http::Route::static_file) {
    const std::string& f = m.file;
    if (f.empty() || f.front() == '/' || f.find('\\') != std::string::npos ||
        f.find('\0') != std::string::npos)
      std::abort();
    std::size_t i = 0;
    while (i <= f.size()) {
      const std::size_t j = std::min(f.find('/', i), f.size());
      const std::string_view seg(f.data() + i, j - i);
      if (seg.empty() || seg.front() == '.') std::abort();
      i = j + 1;
    }
  }
  if (!m.id.empty() && !server::http::valid_id(m.id)) std::abort();
  (void)server::http::mime_type(target);
  (void)server::http::percent_decode(target, true);
  return 0;
}
