// JsonWriter: the JSON that `relief view` answers with, written by hand so that every float is
// printed with %.9g (docs/view_api.md: nine significant digits read back to the same float, the
// numbers an EXR holds), which a general JSON library's shortest double form would not give.
// Non-finite numbers, which JSON has no spelling for, are written as null.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "relief/math/vec.h"

namespace relief {

class JsonWriter {
 public:
  // Containers. A value or container after the first in its container gets its comma here.
  JsonWriter& begin_object() { return open('{'); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array() { return open('['); }
  JsonWriter& end_array() { return close(']'); }
  // An object's key; the next call writes its value.
  JsonWriter& key(std::string_view k) {
    separate();
    string_literal(k);
    out_ += ':';
    after_key_ = true;
    return *this;
  }

  JsonWriter& value(std::string_view s) {
    separate();
    string_literal(s);
    return *this;
  }
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(const std::string& s) { return value(std::string_view(s)); }
  JsonWriter& value(bool b) { return raw(b ? "true" : "false"); }
  JsonWriter& value(int v) { return raw(std::to_string(v)); }
  JsonWriter& value(int64_t v) { return raw(std::to_string(v)); }
  JsonWriter& value(uint64_t v) { return raw(std::to_string(v)); }
  JsonWriter& value(uint32_t v) { return raw(std::to_string(v)); }
  JsonWriter& value(float v) { return real(double(v), "%.9g"); }
  // Doubles that are not float data (rates, seconds): 17 digits, the double's round trip.
  JsonWriter& value(double v) { return real(v, "%.17g"); }
  JsonWriter& value(Vec2f v) { return begin_array().value(v.x).value(v.y).end_array(); }
  JsonWriter& value(Vec3f v) { return begin_array().value(v.x).value(v.y).value(v.z).end_array(); }
  JsonWriter& value(Vec4f v) { return begin_array().value(v.x).value(v.y).value(v.z).value(v.w).end_array(); }
  JsonWriter& null() { return raw("null"); }

  // key(k).value(v) in one call.
  template <class T>
  JsonWriter& field(std::string_view k, const T& v) {
    key(k);
    return value(v);
  }
  JsonWriter& null_field(std::string_view k) { return key(k).null(); }
  // Text that is JSON already (a nested document written elsewhere).
  JsonWriter& json(std::string_view text) { return raw(text); }

  const std::string& str() const { return out_; }

 private:
  std::string out_;
  bool need_comma_ = false, after_key_ = false;

  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (need_comma_) out_ += ',';
    need_comma_ = true;
  }
  JsonWriter& open(char c) {
    separate();
    out_ += c;
    need_comma_ = false;
    return *this;
  }
  JsonWriter& close(char c) {
    out_ += c;
    need_comma_ = true;
    return *this;
  }
  JsonWriter& raw(std::string_view text) {
    separate();
    out_ += text;
    return *this;
  }
  JsonWriter& real(double v, const char* format) {
    if (!std::isfinite(v)) return raw("null");
    char buf[40];
    std::snprintf(buf, sizeof buf, format, v);
    return raw(buf);
  }
  // The length of the well-formed UTF-8 sequence at s[i] (RFC 3629: no overlong forms, no
  // surrogates, nothing past U+10FFFF), 0 for a byte that starts none.
  static size_t utf8_length(std::string_view s, size_t i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    if (n == 0 || i + n > s.size()) return 0;
    uint32_t cp = n == 1 ? c : n == 2 ? c & 0x1f : n == 3 ? c & 0x0f : c & 0x07;
    for (size_t k = 1; k < n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      if ((d >> 6) != 0x2) return 0;
      cp = cp << 6 | (d & 0x3f);
    }
    static const uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
    return n;
  }
  void string_literal(std::string_view s) {
    out_ += '"';
    for (size_t i = 0; i < s.size();) {
      // Names come from files and messages may quote a client's bytes: what is not UTF-8 becomes
      // U+FFFD, so the document always parses.
      const size_t n = utf8_length(s, i);
      if (n == 0) {
        out_ += "\\ufffd";
        ++i;
        continue;
      }
      if (n > 1) {
        out_.append(s.substr(i, n));
        i += n;
        continue;
      }
      const char ch = s[i++];
      const unsigned char c = static_cast<unsigned char>(ch);
      switch (c) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\n': out_ += "\\n"; break;
        case '\r': out_ += "\\r"; break;
        case '\t': out_ += "\\t"; break;
        default:
          if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out_ += buf;
          } else {
            out_ += ch;
          }
      }
    }
    out_ += '"';
  }
};

}  // namespace relief
