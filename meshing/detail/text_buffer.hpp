// Internal to the writers: a growing text buffer with fast number formatting (std::to_chars),
// since the meshes written can have millions of nodes.
#pragma once
#include <charconv>
#include <string>
#include <string_view>
#include <system_error>

namespace medmesh::meshing::detail {

class TextBuffer {
 public:
  explicit TextBuffer(int precision = 0) : precision_(precision) {}

  TextBuffer& operator<<(std::string_view s) { text_.append(s); return *this; }
  TextBuffer& operator<<(char c) { text_.push_back(c); return *this; }
  TextBuffer& operator<<(const char* s) { text_.append(s); return *this; }
  TextBuffer& operator<<(const std::string& s) { text_.append(s); return *this; }
  TextBuffer& operator<<(int v) { return integer(v); }
  TextBuffer& operator<<(long v) { return integer(v); }
  TextBuffer& operator<<(long long v) { return integer(v); }
  TextBuffer& operator<<(unsigned v) { return integer(v); }
  TextBuffer& operator<<(unsigned long v) { return integer(v); }
  TextBuffer& operator<<(unsigned long long v) { return integer(v); }
  TextBuffer& operator<<(double v) {
    char buf[64];
    // Shortest round-trip text by default; fixed significant digits when asked.
    const auto r = precision_ > 0
                       ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision_)
                       : std::to_chars(buf, buf + sizeof buf, v);
    text_.append(buf, r.ptr);
    return *this;
  }

  const std::string& str() const { return text_; }
  void reserve(std::size_t n) { text_.reserve(n); }

 private:
  template <class T>
  TextBuffer& integer(T v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    text_.append(buf, r.ptr);
    return *this;
  }

  std::string text_;
  int precision_ = 0;
};

}  // namespace medmesh::meshing::detail
