#include "io/face_json.hpp"
#include "io/input_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "geometry/face_builder.hpp"
#include "geometry/face_validation.hpp"

namespace medmesh {
namespace {

using nlohmann::json;

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

// "line L, column C" of a 1-based byte position.
std::string line_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// nlohmann reports a number too large for a double (1e400) without a position; a SAX pass
// finds it.
struct OverflowFinder : json::json_sax_t {
  std::size_t position = 0;
  std::string token;
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t pos, const std::string& last, const nlohmann::detail::exception&) override {
    position = pos;
    token = last;
    return false;
  }
};

std::string where(const std::string& source, std::size_t loop) {
  return source + ": loop " + std::to_string(loop);
}

std::string where(const std::string& source, std::size_t loop, std::size_t point) {
  return where(source, loop) + " point " + std::to_string(point);
}

// ------------------------------------------------------------------ fast path
// A strict reader for the usual layout {"loops": [{"points": [[x, y], ...], "bulges": [...]}, ...]}
// (any whitespace, the two loop keys in either order, at most once each). It gives up (nullopt) on
// anything else: other keys, escapes, null, empty arrays, numbers it does not take exactly as
// nlohmann does. The nlohmann reader below then parses the text again and reports every error
// with its usual message, so the fast path changes no message and accepts nothing new. Numbers
// get the values nlohmann gives them: integers through a 64-bit integer (so "-0" is 0), others by
// correctly rounded conversion (std::from_chars, as strtod); out of range gives up.
class FastFaceReader {
 public:
  explicit FastFaceReader(const std::string& text) : p_(text.data()), end_(text.data() + text.size()) {}

  std::optional<std::vector<LoopInput>> read() {
    std::vector<LoopInput> loops;
    ws();
    if (!eat('{') || !key("loops") || !eat('[')) return std::nullopt;
    do {
      LoopInput in;
      if (!loop(in)) return std::nullopt;
      loops.push_back(std::move(in));
    } while (eat(','));
    if (!eat(']') || !eat('}')) return std::nullopt;
    if (p_ != end_) return std::nullopt;
    return loops;
  }

 private:
  const char* p_;
  const char* end_;

  void ws() {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\n' || *p_ == '\r' || *p_ == '\t')) ++p_;
  }
  // The character c (after whitespace), then whitespace.
  bool eat(char c) {
    ws();
    if (p_ == end_ || *p_ != c) return false;
    ++p_;
    ws();
    return true;
  }
  // "name" followed by ':' (plain ASCII key, no escapes).
  bool key(const char* name) {
    ws();
    const std::size_t n = std::char_traits<char>::length(name);
    if (static_cast<std::size_t>(end_ - p_) < n + 2 || p_[0] != '"' || p_[n + 1] != '"') return false;
    if (std::char_traits<char>::compare(p_ + 1, name, n) != 0) return false;
    p_ += n + 2;
    return eat(':');
  }
  bool peek_key(const char* name) const {
    const std::size_t n = std::char_traits<char>::length(name);
    return static_cast<std::size_t>(end_ - p_) >= n + 2 && p_[0] == '"' && p_[n + 1] == '"' &&
           std::char_traits<char>::compare(p_ + 1, name, n) == 0;
  }
  static bool digit(char c) { return c >= '0' && c <= '9'; }
  // A JSON number, converted as nlohmann converts it.
  bool number(double& out) {
    const char* s = p_;
    const char* q = p_;
    bool neg = false;
    if (q != end_ && *q == '-') {
      neg = true;
      ++q;
    }
    if (q == end_ || !digit(*q)) return false;
    const char* int_begin = q;
    if (*q == '0') {
      ++q;
    } else {
      while (q != end_ && digit(*q)) ++q;
    }
    const char* int_end = q;
    bool is_float = false;
    if (q != end_ && *q == '.') {
      ++q;
      if (q == end_ || !digit(*q)) return false;
      while (q != end_ && digit(*q)) ++q;
      is_float = true;
    }
    if (q != end_ && (*q == 'e' || *q == 'E')) {
      ++q;
      if (q != end_ && (*q == '+' || *q == '-')) ++q;
      if (q == end_ || !digit(*q)) return false;
      while (q != end_ && digit(*q)) ++q;
      is_float = true;
    }
    if (!is_float) {
      if (int_end - int_begin > 18) return false;  // beyond what surely fits: leave it to nlohmann
      std::int64_t v = 0;
      for (const char* c = int_begin; c != int_end; ++c) v = v * 10 + (*c - '0');
      out = static_cast<double>(neg ? -v : v);
    } else {
      auto [ptr, ec] = std::from_chars(s, q, out);
      if (ec != std::errc() || ptr != q || !std::isfinite(out)) return false;
    }
    p_ = q;
    ws();
    return true;
  }
  bool points(LoopInput& in) {
    if (!eat('[')) return false;
    do {
      Vec2 v;
      if (!eat('[') || !number(v.x) || !eat(',') || !number(v.y) || !eat(']')) return false;
      in.points.push_back(v);
    } while (eat(','));
    return eat(']');
  }
  bool bulges(LoopInput& in) {
    if (!eat('[')) return false;
    do {
      double b;
      if (!number(b)) return false;
      in.bulges.push_back(b);
    } while (eat(','));
    return eat(']');
  }
  bool loop(LoopInput& in) {
    if (!eat('{')) return false;
    bool have_points = false, have_bulges = false;
    do {
      if (peek_key("points") && !have_points) {
        if (!key("points") || !points(in)) return false;
        have_points = true;
      } else if (peek_key("bulges") && !have_bulges) {
        if (!key("bulges") || !bulges(in)) return false;
        have_bulges = true;
      } else {
        return false;
      }
    } while (eat(','));
    if (!eat('}') || !have_points) return false;
    // The checks of the nlohmann path below, whose messages it gives.
    if (have_bulges && in.bulges.size() != in.points.size()) return false;
    return true;
  }
};

}  // namespace

Face parse_face_json(const std::string& text, const std::string& source, std::vector<std::string>* warnings) {
  if (std::optional<std::vector<LoopInput>> loops = FastFaceReader(text).read()) {
    Face face = build_face(*loops, source, warnings);
    validate_face(face);
    return face;
  }
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    auto at = what.find("] ");
    if (at != std::string::npos) what = what.substr(at + 2);
    throw InputError(source + ": malformed JSON at byte " + std::to_string(e.byte) + ": " + one_line(what));
  } catch (const json::out_of_range& e) {
    OverflowFinder finder;
    json::sax_parse(text, &finder);
    std::string msg = source + ": non-finite number";
    if (!finder.token.empty()) msg += " " + one_line(finder.token);
    if (finder.position > 0)
      msg += " at byte " + std::to_string(finder.position) + " (" + line_column(text, finder.position) + ")";
    throw InputError(msg + ": too large for a double");
  } catch (const json::exception& e) {
    throw InputError(source + ": malformed JSON: " + one_line(e.what()));
  }

  if (!doc.is_object()) throw InputError(source + ": the top level is not an object with a \"loops\" array");
  auto loops_it = doc.find("loops");
  if (loops_it == doc.end()) throw InputError(source + ": missing \"loops\" array");
  if (!loops_it->is_array()) throw InputError(source + ": \"loops\" is not an array");
  if (loops_it->empty()) throw InputError(source + ": \"loops\" is empty");

  std::vector<LoopInput> loops;
  for (std::size_t li = 0; li < loops_it->size(); ++li) {
    const json& jl = (*loops_it)[li];
    if (!jl.is_object()) throw InputError(where(source, li) + " is not an object with a \"points\" array");
    auto pts = jl.find("points");
    if (pts == jl.end()) throw InputError(where(source, li) + " has no \"points\" array");
    if (!pts->is_array()) throw InputError(where(source, li) + ": \"points\" is not an array");
    LoopInput in;
    in.points.reserve(pts->size());
    for (std::size_t pi = 0; pi < pts->size(); ++pi) {
      const json& jp = (*pts)[pi];
      if (!jp.is_array() || jp.size() != 2 || !jp[0].is_number() || !jp[1].is_number())
        throw InputError(where(source, li, pi) + " is not an array of 2 numbers");
      Vec2 p{jp[0].get<double>(), jp[1].get<double>()};
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        throw InputError(where(source, li, pi) + " has a non-finite coordinate");
      in.points.push_back(p);
    }
    auto bul = jl.find("bulges");
    if (bul != jl.end() && !bul->is_null()) {
      if (!bul->is_array()) throw InputError(where(source, li) + ": \"bulges\" is not an array of numbers");
      for (std::size_t bi = 0; bi < bul->size(); ++bi) {
        const json& jb = (*bul)[bi];
        if (!jb.is_number())
          throw InputError(where(source, li) + ": \"bulges\" is not an array of numbers (entry " +
                           std::to_string(bi) + ")");
        double b = jb.get<double>();
        if (!std::isfinite(b))
          throw InputError(where(source, li) + ": bulge " + std::to_string(bi) + " is not finite");
        in.bulges.push_back(b);
      }
      if (in.bulges.size() != in.points.size())
        throw InputError(where(source, li) + " has " + std::to_string(in.points.size()) + " points but " +
                         std::to_string(in.bulges.size()) + " bulges (one per point is needed)");
    }
    loops.push_back(std::move(in));
  }

  Face face = build_face(loops, source, warnings);
  validate_face(face);
  return face;
}

Face read_face_json(const std::string& path, std::vector<std::string>* warnings) {
  std::ifstream in = open_input_file(path);
  std::string text;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0 && in) {  // a regular file: one read
    text.resize(static_cast<std::size_t>(size));
    in.read(text.data(), size);
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (in.gcount() == size) in.peek();  // grown meanwhile: read the rest below
    if (!in.eof() && !in.bad()) text.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } else {
    in.clear();
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (in.bad()) throw InputError(path + ": read error");
  return parse_face_json(text, path, warnings);
}

std::string face_to_json(const Face& face) {
  json loops = json::array();
  for (const Loop& loop : face.loops) {
    json points = json::array();
    json bulges = json::array();
    bool any_arc = false;
    for (int ei : loop.edges) {
      const ObjectEdge& e = face.edges[ei];
      Vec2 a = face.vertices[e.v0].p;
      switch (e.kind) {
        case CurveKind::Line:
          points.push_back({a.x, a.y});
          bulges.push_back(0.0);
          break;
        case CurveKind::Arc: {
          any_arc = true;
          if (std::fabs(e.sweep) > 1.5 * 3.14159265358979323846) {
            // A bulge can not describe a (near) full turn: write two halves.
            double half = 0.5 * e.sweep;
            double am = e.angle0 + half;
            Vec2 m = e.center + Vec2{std::cos(am), std::sin(am)} * e.radius;
            points.push_back({a.x, a.y});
            bulges.push_back(std::tan(half / 4));
            points.push_back({m.x, m.y});
            bulges.push_back(std::tan(half / 4));
          } else {
            points.push_back({a.x, a.y});
            bulges.push_back(std::tan(e.sweep / 4));
          }
          break;
        }
        case CurveKind::Polyline:
          points.push_back({a.x, a.y});
          bulges.push_back(0.0);
          for (std::size_t k = 1; k + 1 < e.polyline.size(); ++k) {
            points.push_back({e.polyline[k].x, e.polyline[k].y});
            bulges.push_back(0.0);
          }
          break;
      }
    }
    json jl = {{"points", points}};
    if (any_arc) jl["bulges"] = bulges;
    loops.push_back(jl);
  }
  json doc = {{"loops", loops}};
  return doc.dump(1) + "\n";
}

}  // namespace medmesh
