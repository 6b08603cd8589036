/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "json_reader.h"

#include <pcl/dss/common/error.h>

#include <charconv>
#include <cmath>

namespace pcl {
namespace dss {
namespace detail {

namespace {

constexpr int kMaxDepth = 64;

class Parser
{
public:
  Parser (const std::string& text, const std::string& source) : text_ (text), source_ (source) {}

  JsonValue
  document ()
  {
    skipSpace ();
    JsonValue v = value (0);
    skipSpace ();
    if (pos_ != text_.size ())
      fail ("text after the end of the value");
    return v;
  }

private:
  [[noreturn]] void
  fail (const std::string& problem) const
  {
    int line = 1, column = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size (); ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else
        ++column;
    }
    throw IOError (source_, "not valid JSON: line " + std::to_string (line) + ", column " + std::to_string (column)
                                + ": " + problem);
  }

  bool
  atEnd () const
  {
    return pos_ >= text_.size ();
  }

  char
  peek () const
  {
    return atEnd () ? '\0' : text_[pos_];
  }

  void
  skipSpace ()
  {
    while (!atEnd () && (peek () == ' ' || peek () == '\t' || peek () == '\n' || peek () == '\r'))
      ++pos_;
  }

  void
  expect (char c)
  {
    if (peek () != c || atEnd ())
      fail (std::string ("expected '") + c + "'");
    ++pos_;
  }

  void
  literal (const char* word)
  {
    for (const char* w = word; *w; ++w, ++pos_)
      if (atEnd () || text_[pos_] != *w)
        fail ("unknown literal (expected true, false or null)");
  }

  JsonValue
  value (int depth)
  {
    if (depth > kMaxDepth)
      fail ("nested more than " + std::to_string (kMaxDepth) + " deep");
    JsonValue v;
    switch (peek ()) {
    case '{':
      v.type = JsonValue::Type::OBJECT;
      object (v, depth);
      break;
    case '[':
      v.type = JsonValue::Type::ARRAY;
      array (v, depth);
      break;
    case '"':
      v.type = JsonValue::Type::STRING;
      v.string = string ();
      break;
    case 't':
      literal ("true");
      v.type = JsonValue::Type::BOOLEAN;
      v.boolean = true;
      break;
    case 'f':
      literal ("false");
      v.type = JsonValue::Type::BOOLEAN;
      break;
    case 'n':
      literal ("null");
      break;
    default:
      if (atEnd ())
        fail ("unexpected end of the text");
      number (v);
    }
    return v;
  }

  void
  object (JsonValue& v, int depth)
  {
    expect ('{');
    skipSpace ();
    if (peek () == '}') {
      ++pos_;
      return;
    }
    for (;;) {
      skipSpace ();
      if (peek () != '"')
        fail ("expected a member name in double quotes");
      std::string key = string ();
      if (v.find (key))
        fail ("member \"" + key + "\" given twice");
      skipSpace ();
      expect (':');
      skipSpace ();
      v.object.emplace_back (std::move (key), value (depth + 1));
      skipSpace ();
      if (peek () == ',') {
        ++pos_;
        continue;
      }
      expect ('}');
      return;
    }
  }

  void
  array (JsonValue& v, int depth)
  {
    expect ('[');
    skipSpace ();
    if (peek () == ']') {
      ++pos_;
      return;
    }
    for (;;) {
      skipSpace ();
      v.array.push_back (value (depth + 1));
      skipSpace ();
      if (peek () == ',') {
        ++pos_;
        continue;
      }
      expect (']');
      return;
    }
  }

  unsigned
  hex4 ()
  {
    unsigned u = 0;
    for (int k = 0; k < 4; ++k, ++pos_) {
      const char c = peek ();
      u <<= 4;
      if (c >= '0' && c <= '9')
        u |= static_cast<unsigned> (c - '0');
      else if (c >= 'a' && c <= 'f')
        u |= static_cast<unsigned> (c - 'a' + 10);
      else if (c >= 'A' && c <= 'F')
        u |= static_cast<unsigned> (c - 'A' + 10);
      else
        fail ("\\u needs 4 hexadecimal digits");
    }
    return u;
  }

  static void
  appendUtf8 (std::string& s, unsigned cp)
  {
    if (cp < 0x80)
      s += static_cast<char> (cp);
    else if (cp < 0x800) {
      s += static_cast<char> (0xC0 | (cp >> 6));
      s += static_cast<char> (0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      s += static_cast<char> (0xE0 | (cp >> 12));
      s += static_cast<char> (0x80 | ((cp >> 6) & 0x3F));
      s += static_cast<char> (0x80 | (cp & 0x3F));
    } else {
      s += static_cast<char> (0xF0 | (cp >> 18));
      s += static_cast<char> (0x80 | ((cp >> 12) & 0x3F));
      s += static_cast<char> (0x80 | ((cp >> 6) & 0x3F));
      s += static_cast<char> (0x80 | (cp & 0x3F));
    }
  }

  std::string
  string ()
  {
    expect ('"');
    std::string s;
    for (;;) {
      if (atEnd ())
        fail ("string without its closing quote");
      const char c = text_[pos_++];
      if (c == '"')
        return s;
      if (static_cast<unsigned char> (c) < 0x20)
        fail ("control character in a string");
      if (c != '\\') {
        s += c;
        continue;
      }
      const char e = peek ();
      ++pos_;
      switch (e) {
      case '"':
      case '\\':
      case '/':
        s += e;
        break;
      case 'b':
        s += '\b';
        break;
      case 'f':
        s += '\f';
        break;
      case 'n':
        s += '\n';
        break;
      case 'r':
        s += '\r';
        break;
      case 't':
        s += '\t';
        break;
      case 'u': {
        unsigned cp = hex4 ();
        if (cp >= 0xDC00 && cp <= 0xDFFF)
          fail ("a lone low surrogate in \\u");
        if (cp >= 0xD800 && cp <= 0xDBFF) {
          if (peek () != '\\' || pos_ + 1 >= text_.size () || text_[pos_ + 1] != 'u')
            fail ("a high surrogate in \\u without its low surrogate");
          pos_ += 2;
          const unsigned lo = hex4 ();
          if (lo < 0xDC00 || lo > 0xDFFF)
            fail ("a high surrogate in \\u without its low surrogate");
          cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        }
        appendUtf8 (s, cp);
        break;
      }
      default:
        fail ("unknown escape in a string");
      }
    }
  }

  void
  digits ()
  {
    if (!(peek () >= '0' && peek () <= '9'))
      fail ("expected a digit");
    while (peek () >= '0' && peek () <= '9')
      ++pos_;
  }

  void
  number (JsonValue& v)
  {
    const std::size_t start = pos_;
    if (peek () == '-')
      ++pos_;
    if (peek () == '0')
      ++pos_;
    else if (peek () >= '1' && peek () <= '9')
      digits ();
    else
      fail ("expected a value");
    v.integer = true;
    if (peek () == '.') {
      ++pos_;
      digits ();
      v.integer = false;
    }
    if (peek () == 'e' || peek () == 'E') {
      ++pos_;
      if (peek () == '+' || peek () == '-')
        ++pos_;
      digits ();
      v.integer = false;
    }
    v.type = JsonValue::Type::NUMBER;
    // from_chars: the C locale's decimal point whatever the process's locale
    const auto r = std::from_chars (text_.data () + start, text_.data () + pos_, v.number);
    if (r.ec != std::errc () || r.ptr != text_.data () + pos_ || !std::isfinite (v.number))
      fail ("number out of range");
  }

  const std::string& text_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

} // namespace

const JsonValue*
JsonValue::find (const std::string& key) const
{
  for (const auto& kv : object)
    if (kv.first == key)
      return &kv.second;
  return nullptr;
}

JsonValue
parseJson (const std::string& text, const std::string& source)
{
  return Parser (text, source).document ();
}

} // namespace detail
} // namespace dss
} // namespace pcl
