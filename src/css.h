// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The subset of CSS that SVG documents use for paint: <style> sheets of rules with type, class,
// id, universal and attribute selectors, descendant and child combinators, and declaration blocks
// (also the style="" attribute's). Private to src/; the SVG reader is its one user. docs/svg.md
// ("Style sheets") says what is applied and what is skipped with a warning.

#include "number.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace kerf::detail {

struct CssDeclaration {
  std::string property;  // lower case
  std::string value;     // trimmed, without "!important"
  bool important = false;
};

/// One compound selector: every test must hold for the element.
struct CssCompound {
  enum class Op : std::uint8_t { Exists, Equals, Word, Prefix, Suffix, Contains, Dash };
  struct AttributeTest {
    std::string name, value;
    Op op = Op::Exists;
  };
  std::string type;  // local element name; empty for any
  std::string id;
  std::vector<std::string> classes;
  std::vector<AttributeTest> attributes;
};

/// Compounds left to right; combinators[i] joins compounds[i] and compounds[i + 1]: ' ' for a
/// descendant, '>' for a child.
struct CssSelector {
  std::vector<CssCompound> compounds;
  std::vector<char> combinators;
  std::uint32_t specificity = 0;  // ids << 16 | classes and attributes << 8 | types, each saturated
};

struct CssRule {
  CssSelector selector;
  std::uint32_t order = 0;  // position in the document's sheets, for the cascade's last tie-break
  std::shared_ptr<const std::vector<CssDeclaration>> declarations;  // shared by a selector list
};

/// Something in a sheet that is not applied: `what` names it for the warning.
struct CssSkipped {
  std::string what;
  std::size_t offset = 0;  // in the sheet's text
};

inline char ascii_lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

/// The text with comments replaced by a space each (an unterminated comment runs to the end), as
/// CSS tokenizing does before anything else; offsets are kept.
inline std::string css_strip_comments(std::string_view s) {
  std::string out(s);
  for (std::size_t i = 0; i + 1 < out.size(); ++i) {
    if (out[i] == '"' || out[i] == '\'') {  // strings keep their "/*"
      const char q = out[i];
      for (++i; i < out.size() && out[i] != q && out[i] != '\n'; ++i)
        if (out[i] == '\\') ++i;
      continue;
    }
    if (out[i] != '/' || out[i + 1] != '*') continue;
    std::size_t end = out.find("*/", i + 2);
    end = end == std::string::npos ? out.size() : end + 2;
    std::fill(out.begin() + static_cast<std::ptrdiff_t>(i), out.begin() + static_cast<std::ptrdiff_t>(end), ' ');
    i = end - 1;
  }
  return out;
}

/// Index of the first `stop` character at nesting depth 0 from i (quotes, (), [] and {} nest), or
/// s.size().
inline std::size_t css_find_top(std::string_view s, std::size_t i, std::string_view stop) {
  int depth = 0;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (depth == 0 && stop.find(c) != std::string_view::npos) return i;
    if (c == '"' || c == '\'') {
      for (++i; i < s.size() && s[i] != c; ++i)
        if (s[i] == '\\') ++i;
    } else if (c == '(' || c == '[' || c == '{') {
      ++depth;
    } else if ((c == ')' || c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return s.size();
}

/// A declaration block ("fill: red; stroke: blue !important"), comments already stripped or
/// not. Declarations without a colon or a name are dropped, as CSS drops them.
inline std::vector<CssDeclaration> css_parse_declarations(std::string_view block) {
  const std::string text = css_strip_comments(block);
  const std::string_view s = text;
  std::vector<CssDeclaration> out;
  std::size_t i = 0;
  while (i <= s.size()) {
    const std::size_t semi = css_find_top(s, i, ";");
    const std::string_view decl = s.substr(i, semi - i);
    i = semi + 1;
    const std::size_t colon = decl.find(':');
    if (colon == std::string_view::npos) continue;
    const std::string_view name = trim(decl.substr(0, colon));
    std::string_view value = trim(decl.substr(colon + 1));
    if (name.empty()) continue;
    CssDeclaration d;
    for (char c : name) d.property += ascii_lower(c);
    if (const std::size_t bang = value.rfind('!'); bang != std::string_view::npos) {
      std::string word;
      for (char c : trim(value.substr(bang + 1))) word += ascii_lower(c);
      if (word == "important") {
        d.important = true;
        value = trim(value.substr(0, bang));
      }
    }
    d.value = std::string(value);
    out.push_back(std::move(d));
  }
  return out;
}

inline bool css_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || is_digit(c) || c == '-' || c == '_' ||
         static_cast<unsigned char>(c) >= 0x80;
}

/// Parses one selector ("g.leaf > path", "#a", "[fill=red]", "*"). nullopt, with `why` set, for
/// what kerf does not match (pseudo-classes and elements, sibling combinators, namespaces,
/// escapes, more than 16 compounds) and for what is not a selector.
inline std::optional<CssSelector> css_parse_selector(std::string_view s, std::string& why) {
  s = trim(s);
  CssSelector sel;
  std::size_t i = 0;
  auto name_at = [&](std::size_t& j) {
    const std::size_t b = j;
    while (j < s.size() && css_name_char(s[j])) ++j;
    return std::string(s.substr(b, j - b));
  };
  std::uint32_t ids = 0, classes = 0, types = 0;
  while (true) {
    CssCompound c;
    bool any = false;
    if (i < s.size() && s[i] == '*') {
      ++i, any = true;
    } else if (i < s.size() && css_name_char(s[i]) && !is_digit(s[i])) {
      c.type = name_at(i), any = true, ++types;
    }
    while (i < s.size()) {
      const char k = s[i];
      if (k == '#' || k == '.') {
        ++i;
        std::string nm = name_at(i);
        if (nm.empty()) return why = "an empty id or class", std::nullopt;
        if (k == '#') c.id = std::move(nm), ++ids;
        else c.classes.push_back(std::move(nm)), ++classes;
        any = true;
      } else if (k == '[') {
        const std::size_t close = css_find_top(s, i + 1, "]");
        if (close == s.size()) return why = "an unclosed attribute selector", std::nullopt;
        const std::string_view body = trim(s.substr(i + 1, close - i - 1));
        i = close + 1;
        CssCompound::AttributeTest t;
        std::size_t j = 0;
        while (j < body.size() && css_name_char(body[j])) ++j;
        t.name = std::string(body.substr(0, j));
        if (t.name.empty()) return why = "an attribute selector without a name", std::nullopt;
        std::string_view rest = trim(body.substr(j));
        if (!rest.empty()) {
          static constexpr std::pair<std::string_view, CssCompound::Op> kOps[] = {
              {"~=", CssCompound::Op::Word},     {"^=", CssCompound::Op::Prefix}, {"$=", CssCompound::Op::Suffix},
              {"*=", CssCompound::Op::Contains}, {"|=", CssCompound::Op::Dash},   {"=", CssCompound::Op::Equals}};
          bool found = false;
          for (const auto& [tok, op] : kOps)
            if (rest.substr(0, tok.size()) == tok) {
              t.op = op, rest = trim(rest.substr(tok.size())), found = true;
              break;
            }
          if (!found || rest.empty()) return why = "an attribute selector with an operator kerf does not know", std::nullopt;
          if (rest.front() == '"' || rest.front() == '\'') {
            if (rest.size() < 2 || rest.back() != rest.front()) return why = "an attribute selector with flags", std::nullopt;
            t.value = std::string(rest.substr(1, rest.size() - 2));
          } else {
            for (char ch : rest)
              if (!css_name_char(ch)) return why = "an attribute selector with flags", std::nullopt;
            t.value = std::string(rest);
          }
        }
        c.attributes.push_back(std::move(t)), ++classes, any = true;
      } else {
        break;
      }
    }
    if (!any) return why = i < s.size() ? std::string("a selector with '") + s[i] + "'" : "an empty selector", std::nullopt;
    sel.compounds.push_back(std::move(c));
    if (sel.compounds.size() > 16) return why = "a selector of more than 16 compounds", std::nullopt;
    if (i == s.size()) break;
    const std::size_t b = i;
    while (i < s.size() && is_svg_space(s[i])) ++i;
    if (i < s.size() && s[i] == '>') {
      ++i;
      while (i < s.size() && is_svg_space(s[i])) ++i;
      sel.combinators.push_back('>');
    } else if (i > b && i < s.size()) {
      sel.combinators.push_back(' ');
    } else {
      const char k = s[i];
      return why = k == ':'   ? "a pseudo-class or pseudo-element selector"
                   : k == '+' || k == '~' ? "a sibling combinator"
                   : k == '|' ? "a namespace selector"
                   : k == '\\' ? "an escaped selector"
                               : std::string("a selector with '") + k + "'",
             std::nullopt;
    }
  }
  auto sat = [](std::uint32_t v) { return std::min<std::uint32_t>(v, 255); };
  sel.specificity = sat(ids) << 16 | sat(classes) << 8 | sat(types);
  return sel;
}

/// The rules of a document's style sheets, indexed by their last compound's most selective test.
struct Stylesheet {
  std::vector<CssRule> rules;
  std::unordered_map<std::string, std::vector<std::uint32_t>> by_id, by_class, by_type;
  std::vector<std::uint32_t> universal;

  bool empty() const { return rules.empty(); }

  /// Adds the rules of one sheet's text; at-rules (@media, @import, ...) and selectors kerf does
  /// not match are skipped and listed in `skipped`.
  void add(std::string_view sheet, std::vector<CssSkipped>& skipped) {
    const std::string text = css_strip_comments(sheet);
    const std::string_view s = text;
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && is_svg_space(s[i])) ++i;
      if (s.substr(i, 4) == "<!--") { i += 4; continue; }
      if (s.substr(i, 3) == "-->") { i += 3; continue; }
      if (i >= s.size()) break;
      if (s[i] == '@') {
        std::size_t j = i + 1;
        while (j < s.size() && css_name_char(s[j])) ++j;
        skipped.push_back({"the at-rule " + std::string(s.substr(i, j - i)), i});
        j = css_find_top(s, i, ";{");
        if (j < s.size() && s[j] == '{') j = css_find_top(s, j + 1, "}");
        i = j + 1;
        continue;
      }
      const std::size_t open = css_find_top(s, i, "{");
      if (open == s.size()) {
        skipped.push_back({"text after the last rule", i});
        break;
      }
      const std::size_t close = css_find_top(s, open + 1, "}");
      auto decls = std::make_shared<const std::vector<CssDeclaration>>(css_parse_declarations(s.substr(open + 1, close - open - 1)));
      const std::string_view prelude = s.substr(i, open - i);
      std::size_t p = 0;
      while (p <= prelude.size()) {
        const std::size_t comma = css_find_top(prelude, p, ",");
        std::string why;
        if (auto sel = css_parse_selector(prelude.substr(p, comma - p), why)) {
          add_rule(std::move(*sel), decls);
        } else {
          skipped.push_back({"a rule with " + why + " (\"" + std::string(trim(prelude.substr(p, comma - p))) + "\")", i + p});
        }
        p = comma + 1;
      }
      i = close + 1;
    }
  }

 private:
  void add_rule(CssSelector sel, std::shared_ptr<const std::vector<CssDeclaration>> decls) {
    const auto k = static_cast<std::uint32_t>(rules.size());
    const CssCompound& last = sel.compounds.back();
    if (!last.id.empty()) by_id[last.id].push_back(k);
    else if (!last.classes.empty()) by_class[last.classes.front()].push_back(k);
    else if (!last.type.empty()) by_type[last.type].push_back(k);
    else universal.push_back(k);
    rules.push_back({std::move(sel), k, std::move(decls)});
  }
};

/// Whitespace-separated words of v, each once.
inline std::vector<std::string_view> css_words(std::string_view v) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < v.size()) {
    while (i < v.size() && is_svg_space(v[i])) ++i;
    const std::size_t b = i;
    while (i < v.size() && !is_svg_space(v[i])) ++i;
    if (i > b && std::find(out.begin(), out.end(), v.substr(b, i - b)) == out.end()) out.push_back(v.substr(b, i - b));
  }
  return out;
}

/// Matching of selectors against a document tree seen through `Access`:
///   std::string_view name(Node)   the element's local name
///   std::optional<std::string_view> attribute(Node, const std::string&)
///   Node parent(Node)             the parent element; a Node that tests false at the top
/// `budget` counts compound tests over the whole document: when it runs out, matching stops
/// (no more matches) and `exhausted` is set, for the caller's work-limit error.
template <class Node, class Access>
class CssMatcher {
 public:
  CssMatcher(const Stylesheet& sheet, const Access& access, std::uint64_t budget) : sheet_(sheet), access_(access), budget_(budget) {}

  bool exhausted() const { return exhausted_; }

  /// The rules that match n, in cascade order (specificity, then document order).
  std::vector<const CssRule*> matching(const Node& n) {
    std::vector<const CssRule*> out;
    if (sheet_.empty()) return out;
    anc_.clear();
    for (Node a = n; a && anc_.size() < 4096; a = access_.parent(a)) anc_.push_back(a);
    if (info_.size() < anc_.size()) info_.resize(anc_.size());
    for (std::size_t d = 0; d < anc_.size(); ++d) info_[d].ready = false;
    auto consider = [&](const std::vector<std::uint32_t>& ks) {
      for (std::uint32_t k : ks)
        if (matches(sheet_.rules[k].selector)) out.push_back(&sheet_.rules[k]);
    };
    if (auto id = access_.attribute(n, kId))
      if (auto it = sheet_.by_id.find(std::string(*id)); it != sheet_.by_id.end()) consider(it->second);
    if (auto cls = access_.attribute(n, kClass))
      for (std::string_view c : css_words(*cls))
        if (auto it = sheet_.by_class.find(std::string(c)); it != sheet_.by_class.end()) consider(it->second);
    if (auto it = sheet_.by_type.find(std::string(access_.name(n))); it != sheet_.by_type.end()) consider(it->second);
    consider(sheet_.universal);
    std::sort(out.begin(), out.end(), [](const CssRule* a, const CssRule* b) {
      return a->selector.specificity != b->selector.specificity ? a->selector.specificity < b->selector.specificity : a->order < b->order;
    });
    return out;
  }

 private:
  bool compound(const CssCompound& c, std::size_t d) {
    const Node& n = anc_[d];
    if (budget_ == 0) {
      exhausted_ = true;
      return false;
    }
    --budget_;
    Info& f = info_[d];
    if (!f.ready) {
      f.ready = true;
      f.name = access_.name(n);
      f.id = access_.attribute(n, kId);
      f.classes.clear();
      if (const auto cls = access_.attribute(n, kClass)) f.classes = css_words(*cls);
    }
    if (!c.type.empty() && f.name != c.type) return false;
    if (!c.id.empty() && (!f.id || *f.id != c.id)) return false;
    for (const std::string& w : c.classes)
      if (std::find(f.classes.begin(), f.classes.end(), std::string_view(w)) == f.classes.end()) return false;
    for (const CssCompound::AttributeTest& t : c.attributes) {
      const auto v = access_.attribute(n, t.name);
      if (!v) return false;
      const std::string_view a = *v, b = t.value;
      bool ok = true;
      switch (t.op) {
        case CssCompound::Op::Exists: break;
        case CssCompound::Op::Equals: ok = a == b; break;
        case CssCompound::Op::Word: {
          const auto words = css_words(a);
          ok = std::find(words.begin(), words.end(), b) != words.end();
          break;
        }
        case CssCompound::Op::Prefix: ok = !b.empty() && a.substr(0, b.size()) == b; break;
        case CssCompound::Op::Suffix: ok = !b.empty() && a.size() >= b.size() && a.substr(a.size() - b.size()) == b; break;
        case CssCompound::Op::Contains: ok = !b.empty() && a.find(b) != std::string_view::npos; break;
        case CssCompound::Op::Dash: ok = a == b || (a.size() > b.size() && a.substr(0, b.size()) == b && a[b.size()] == '-'); break;
      }
      if (!ok) return false;
    }
    return true;
  }

  // Right to left over the element's ancestors: match(i, d) is "compounds[0..i] match with
  // compounds[i] at ancestor d", reach(i, d) is "match(i, e) for some e >= d"; each is decided once
  // per (element, rule) (generation-stamped memos, so nothing is cleared), which bounds a
  // selector's work by compounds x depth. The common case, the last compound failing on the
  // element itself, is one test.
  bool matches(const CssSelector& sel) {
    const std::size_t k = sel.compounds.size();
    if (!compound(sel.compounds[k - 1], 0)) return false;
    if (k == 1) return true;
    sel_ = &sel;
    if (memo_.size() < k * anc_.size()) memo_.resize(k * anc_.size());
    if (++gen_ == 0) {
      for (Memo& m : memo_) m = Memo{};
      gen_ = 1;
    }
    return above(k - 1, 0);
  }
  // Whether compounds[0..i-1] match above ancestor d, compounds[i] holding at d.
  bool above(std::size_t i, std::size_t d) {
    if (d + 1 >= anc_.size()) return false;
    return sel_->combinators[i - 1] == '>' ? match(i - 1, d + 1) : reach(i - 1, d + 1);
  }
  bool match(std::size_t i, std::size_t d) {
    Memo& m = memo_[i * anc_.size() + d];
    if (m.match_gen == gen_) return m.match;
    const bool ok = compound(sel_->compounds[i], d) && (i == 0 || above(i, d));
    Memo& m2 = memo_[i * anc_.size() + d];  // (the memo does not move: sized before the walk)
    m2.match_gen = gen_, m2.match = ok;
    return ok;
  }
  bool reach(std::size_t i, std::size_t d) {
    std::size_t e = d;
    bool found = false;
    for (; e < anc_.size() && !exhausted_; ++e) {
      const Memo& m = memo_[i * anc_.size() + e];
      if (m.reach_gen == gen_) {
        found = m.reach;
        break;
      }
      if (match(i, e)) {
        found = true;
        break;
      }
    }
    for (std::size_t f = d; f < e && f < anc_.size(); ++f) memo_[i * anc_.size() + f].reach_gen = gen_, memo_[i * anc_.size() + f].reach = found;
    return found;
  }

  struct Info {  // an ancestor's name, id and classes, read when first tested
    bool ready = false;
    std::string_view name;
    std::optional<std::string_view> id;
    std::vector<std::string_view> classes;
  };
  inline static const std::string kId = "id", kClass = "class";
  const Stylesheet& sheet_;
  const Access& access_;
  std::vector<Info> info_;
  std::uint64_t budget_;
  bool exhausted_ = false;
  struct Memo {
    std::uint32_t match_gen = 0, reach_gen = 0;
    bool match = false, reach = false;
  };
  std::vector<Node> anc_;
  std::vector<Memo> memo_;
  std::uint32_t gen_ = 0;
  const CssSelector* sel_ = nullptr;
};

}  // namespace kerf::detail
