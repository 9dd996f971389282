#!/usr/bin/env python3
"""Size limits (issue 24): no C++ function over 150 lines, no class, struct or union over 300.

Usage: check-sizes.py [--root DIR] [--max-function N] [--max-class N] [PATH ...]
       check-sizes.py --self-test

PATHs (files or directories, default lib/src lib/include app python under --root) are scanned
for *.cpp, *.hpp, *.h, *.cc. Every offender is printed as

    file:line kind name N lines

and the exit code is 1 if there is one, else 0. N counts the lines from the opening brace of the
body to its closing brace, both included (so a one-line body is 1 line, and the signature lines
above the brace do not count). Excepted: the body of PYBIND11_MODULE (python/module.cpp's module
table, issue 24).

How: a scanner, no compiler. It blanks comments, string and character literals (raw strings
R"d(...)d" with any delimiter, digit separators 1'000 are not characters) and preprocessor lines,
keeping the line structure, then matches braces. A brace block at namespace or class scope is
  - a class if its head (the text since the previous ; { or }) starts, after any
    template<...>, with class, struct or union ("enum class" is an enum, not counted);
  - a function if its head has a parenthesised parameter list ending the head (followed only by
    qualifiers: const, noexcept(...), override, -> T, a constructor's member initialisers, try),
    or if it is a lambda (namespace-scope "auto f = [..](..) {");
  - otherwise (namespace, extern "C", enum, initialiser, ...) not counted; namespaces and
    extern "C" are transparent, so what they hold is classified in turn.
Everything inside a function belongs to that function (its lambdas and local classes included).
"""

import argparse
import os
import re
import sys

EXCEPTED_FUNCTIONS = {"PYBIND11_MODULE"}
DEFAULT_PATHS = ["lib/src", "lib/include", "app", "python"]
SUFFIXES = (".cpp", ".hpp", ".h", ".cc", ".cxx")

IDENT = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


def blank(text):
    """text with comments, literals and preprocessor lines replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    at_line_start = True  # only whitespace since the last newline
    while i < n:
        c = text[i]
        if c == "\n":
            out.append(c)
            i += 1
            at_line_start = True
            continue
        if at_line_start and c == "#":
            # a preprocessor directive, with its backslash continuations
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                # a comment inside a directive may run past its line
                if text.startswith("/*", i):
                    j = text.find("*/", i + 2)
                    j = n if j < 0 else j + 2
                    out.append(re.sub(r"[^\n]", " ", text[i:j]))
                    i = j
                    continue
                out.append(" ")
                i += 1
            continue
        if not c.isspace():
            at_line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == '"':
            # a raw string: R" preceded by an optional encoding prefix, not by an identifier
            k = i - 1
            if k >= 0 and text[k] == "R":
                p = k
                while p > 0 and text[p - 1] in "u8LU":
                    p -= 1
                prefix = text[p:k]
                before = text[p - 1] if p > 0 else " "
                if prefix in ("", "u8", "u", "U", "L") and not (before.isalnum() or before == "_"):
                    paren = text.find("(", i + 1)
                    delim = text[i + 1:paren]
                    if paren >= 0 and len(delim) <= 16 and not re.search(r"[\s\\()]", delim):
                        close = ")" + delim + '"'
                        j = text.find(close, paren + 1)
                        j = n if j < 0 else j + len(close)
                        out.append(re.sub(r"[^\n]", " ", text[i:j]))
                        i = j
                        continue
            j = i + 1
            while j < n and text[j] != '"' and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == "'":
            # a digit separator (1'000'000, 0xFF'FF) when the run of word characters before it
            # starts with a digit; else a character literal ('{', u8'x', L'\'')
            p = i
            while p > 0 and (text[p - 1].isalnum() or text[p - 1] in "_'."):
                p -= 1
            if p < i and text[p].isdigit():
                out.append(c)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != "'" and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        out.append(c)
        i += 1
    return "".join(out)


def strip_templates(head):
    """head without leading template<...> clauses and attributes [[...]]."""
    h = head.lstrip()
    while True:
        if h.startswith("[["):
            j = h.find("]]")
            if j < 0:
                return h
            h = h[j + 2:].lstrip()
            continue
        m = re.match(r"template\s*<", h)
        if not m:
            return h
        depth, j = 0, m.end() - 1
        while j < len(h):
            if h[j] == "<":
                depth += 1
            elif h[j] == ">":
                depth -= 1
                if depth == 0:
                    break
            j += 1
        h = h[j + 1:].lstrip()


def matching_open(s, close_idx):
    """Index of the ( matching the ) at close_idx in s, or -1."""
    depth = 0
    for j in range(close_idx, -1, -1):
        if s[j] == ")":
            depth += 1
        elif s[j] == "(":
            depth -= 1
            if depth == 0:
                return j
    return -1


TRAILING = re.compile(
    r"(\s*(const|volatile|noexcept|override|final|mutable|constexpr|try|&&|&))*\s*$")


def function_name(head):
    """The function's name if head (blanked, one line) ends a function declarator, else None."""
    h = head.strip()
    if not h:
        return None
    # a constructor's member initialiser list: "X::X(int a) : a_(a), b_{a}" -> "X::X(int a)"
    # (a single ':' not part of '::', after the parameter list's ')')
    for m in re.finditer(r"\)\s*(const\s*)?(noexcept\s*)?:(?!:)", h):
        if matching_open(h, m.start()) >= 0:
            h = h[:m.start() + 1]
            break
    # a trailing return type "-> T"
    arrow = h.rfind("->")
    if arrow >= 0 and ")" in h[:arrow]:
        cand = h[:arrow].rstrip()
        if cand.endswith(")") or TRAILING.sub("", cand).endswith(")"):
            h = cand
    # noexcept(expr)
    h = re.sub(r"noexcept\s*\([^()]*\)\s*$", "", h).rstrip()
    h = TRAILING.sub("", h).rstrip()
    if not h.endswith(")"):
        return None
    open_ = matching_open(h, len(h) - 1)
    if open_ <= 0:
        return None
    before = h[:open_].rstrip()
    # a lambda: [captures](params)
    if before.endswith("]"):
        return lambda_name(before)
    m = re.search(r"((?:[A-Za-z_][A-Za-z_0-9]*\s*(?:<[^;{}()]*>)?\s*::\s*)*~?\s*"
                  r"(?:operator\s*(?:\(\s*\)|[^\sA-Za-z_0-9(][^\s(]*|[A-Za-z_][A-Za-z_0-9:<>\s*&]*)"
                  r"|[A-Za-z_][A-Za-z_0-9]*))\s*$", before)
    if not m:
        return None
    name = re.sub(r"\s+", "", m.group(1))
    if name in ("if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignas"):
        return None
    # "X x = f(...)" or "auto v = T(...)" is an initialiser, not a declarator
    prefix = before[:m.start()]
    if re.search(r"(?<![=!<>])=(?!=)", prefix):
        return None
    return name


def lambda_name(before):
    m = re.search(r"([A-Za-z_][A-Za-z_0-9]*)\s*=\s*\[[^\]]*\]$", before)
    return (m.group(1) if m else "") + "<lambda>"


def classify(head):
    """('class', name), ('function', name), ('transparent', _) or ('other', _)."""
    h = strip_templates(" ".join(head.split()))
    if re.match(r"(inline\s+)?namespace\b", h) or re.match(r"extern\s*$", h) or h == "extern":
        return "transparent", ""
    if re.match(r"(typedef\s+)?enum\b", h):
        return "other", ""
    m = re.match(r"(?:typedef\s+)?(class|struct|union)\b\s*(?:alignas\s*\([^)]*\)\s*)?"
                 r"(?:\[\[[^\]]*\]\]\s*)?([A-Za-z_][A-Za-z_0-9:]*)?", h)
    if m and not h.rstrip().endswith(")"):
        return "class", m.group(2) or "<anonymous>"
    # a namespace-scope lambda without a parameter list: auto f = [..] {
    if re.search(r"=\s*\[[^\]]*\]\s*(mutable\s*)?$", h):
        return "function", lambda_name(h.rstrip().removesuffix("mutable").rstrip())
    name = function_name(h)
    if name is not None:
        return "function", name
    return "other", ""


# ") : a_(1), b_" or ") noexcept : b_" ending in a member's name: the next { initialises it
CTOR_INIT_MEMBER = re.compile(r"\)\s*(const\s*)?(noexcept\s*)?:(?!:)[^;]*[A-Za-z_0-9>]\s*$")


def scan(text):
    """Yield (kind, name, first_line, n_lines) for every class and function body in text."""
    s = blank(text)
    line_of = []
    line = 1
    for ch in s:
        line_of.append(line)
        if ch == "\n":
            line += 1
    # stack of (kind, name, open_index, paren count outside); kind: class, function,
    # transparent, other, or inner (a brace inside a head: "f(std::max({a, b}))", "X() : a_{1}")
    stack = []
    head_start = 0
    paren = 0
    for i, ch in enumerate(s):
        inner = any(k == "inner" for k, _, _, _ in stack)
        if ch == "(":
            paren += 1
        elif ch == ")":
            paren = max(0, paren - 1)
        elif ch == ";" and paren == 0 and not inner:
            head_start = i + 1
        elif ch == "{":
            in_function = any(k == "function" for k, _, _, _ in stack)
            top = stack[-1][0] if stack else "transparent"
            if inner:
                kind, name = "inner", ""
            elif in_function or top not in ("transparent", "class"):
                kind, name = "other", ""
            elif paren > 0 or CTOR_INIT_MEMBER.search(s[head_start:i]):
                kind, name = "inner", ""
            else:
                kind, name = classify(s[head_start:i])
            stack.append((kind, name, i, paren))
            if kind != "inner":
                head_start = i + 1
            paren = 0
        elif ch == "}":
            if not stack:
                continue
            kind, name, open_, paren = stack.pop()
            if kind == "inner":
                continue
            if kind in ("class", "function"):
                end = i
                if kind == "function":
                    end = after_handlers(s, i)  # a function try block's catch clauses
                yield kind, name, line_of[open_], line_of[end] - line_of[open_] + 1
            head_start = i + 1
            paren = 0


def after_handlers(s, close):
    """The closing brace of the last catch clause following the } at close, or close."""
    while True:
        m = re.compile(r"\s*catch\s*\(").match(s, close + 1)
        if not m:
            return close
        j = m.end() - 1
        depth = 0
        while j < len(s):  # the handler's (...)
            depth += {"(": 1, ")": -1}.get(s[j], 0)
            if depth == 0:
                break
            j += 1
        j = s.find("{", j)
        if j < 0:
            return close
        depth = 0
        while j < len(s):
            depth += {"{": 1, "}": -1}.get(s[j], 0)
            if depth == 0:
                break
            j += 1
        close = min(j, len(s) - 1)


def files_under(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
        elif os.path.isdir(p):
            for d, dirs, names in os.walk(p):
                dirs.sort()
                for f in sorted(names):
                    if f.endswith(SUFFIXES):
                        yield os.path.join(d, f)
        else:
            raise SystemExit(f"check-sizes: no such file or directory: {p}")


def offenders(text, max_function, max_class):
    out = []
    for kind, name, line, n in scan(text):
        limit = max_function if kind == "function" else max_class
        if n > limit and name not in EXCEPTED_FUNCTIONS:
            out.append((line, kind, name, n))
    return out


# ---- self-test: the scanner on known cases ----------------------------------------------------

def body(n, fill="    x += 1;\n"):
    """n lines from the opening brace to the closing one."""
    return "{\n" + fill * (n - 2) + "}\n"


def self_test():
    failures = []

    def expect(what, text, want):
        got = sorted((k, nm, n) for k, nm, _, n in scan(text))
        if got != sorted(want):
            failures.append(what)
            print(f"FAIL {what}:\n  got  {got}\n  want {sorted(want)}")

    expect("plain function", "int f(int a) " + body(10), [("function", "f", 10)])
    expect("signature on lines above the brace",
           "static std::vector<int>\nf(int a,\n  int b)\n" + body(5), [("function", "f", 5)])
    expect("namespaces are transparent",
           "namespace a { namespace { void g() " + body(4) + "} }", [("function", "g", 4)])
    expect("extern C is transparent", 'extern "C" { int h() ' + body(3) + "}",
           [("function", "h", 3)])
    expect("braces in comments and strings",
           "void f() {\n  // }}}\n  /* { */ s = \"}\";\n  c = '}'; d = '\\'';\n}\n",
           [("function", "f", 5)])
    expect("raw string with a delimiter holding )\" and braces",
           'void f() {\n  auto s = R"xy(}\n)"\n} )xy";\n  g();\n}\n', [("function", "f", 6)])
    expect("digit separator is not a character literal",
           "void f() {\n  int n = 1'000'000;\n  if (0xFF'FF > n) { n = 1'000; }\n}\nvoid g() {\n}\n",
           [("function", "f", 4), ("function", "g", 2)])
    expect("class with inline members and a nested struct",
           "class Search {\npublic:\n  Search(int a) : a_(a), b_{a} {\n  }\n"
           "  int get() const noexcept { return a_; }\n  struct Node {\n    int x;\n  };\n"
           "private:\n  int a_, b_;\n};\n",
           [("class", "Search", 11), ("function", "Search", 2), ("function", "get", 1),
            ("class", "Node", 3)])
    expect("enum class is not a class, template<class T> is not a class",
           "enum class E {\n a,\n b\n};\ntemplate <class T>\nT twice(T x) {\n  return x + x;\n}\n",
           [("function", "twice", 3)])
    expect("struct with base and final",
           "struct A final : public B<int> {\n  int x;\n};\n", [("class", "A", 3)])
    expect("lambdas inside a function count for the function",
           "void f() {\n  auto g = [&](int x) {\n    return x;\n  };\n  if (a) {\n  }\n}\n",
           [("function", "f", 7)])
    expect("initialisers are not functions",
           "const std::vector<int> v = {\n 1,\n 2,\n};\nint w{3};\nFoo x = make(1) ;\n", [])
    expect("namespace-scope lambda", "auto f = [](int x) {\n  return x;\n};\n",
           [("function", "f<lambda>", 3)])
    expect("qualified member, trailing return, operator",
           "auto X::size() const -> std::size_t {\n return 1;\n}\n"
           "bool operator==(const A& a, const A& b) {\n return true;\n}\n"
           "int Y::operator()(int) const {\n return 0;\n}\n",
           [("function", "X::size", 3), ("function", "operator==", 3),
            ("function", "Y::operator()", 3)])
    expect("function try block, its handlers included",
           "int main() try {\n  f();\n} catch (const E& e) {\n  return 2;\n} catch (...) {\n  return 3;\n}\n",
           [("function", "main", 7)])
    expect("braces inside a head's parentheses and a braced member initialiser",
           "struct P {\n  P(int a)\n    : s_(std::max({a, 1})), t_{{a, 1}} {\n    f();\n  }\n  int s_, t_;\n};\n",
           [("class", "P", 7), ("function", "P", 3)])
    expect("preprocessor lines hold no braces",
           "#define OPEN {\n#define LONG(x) \\\n  { x }\nvoid f() {\n}\n", [("function", "f", 2)])
    expect("a template function returning a type with parentheses inside template args",
           "template <typename F>\nstd::function<void(int)> wrap(F f) {\n  return f;\n}\n",
           [("function", "wrap", 3)])

    # the limit and the exception
    big = "PYBIND11_MODULE(massx, m) " + body(400) + "void small() " + body(150) + \
        "void large() " + body(151) + "struct S " + body(301) + "class C " + body(300)
    got = [(k, nm, n) for _, k, nm, n in offenders(big, 150, 300)]
    want = [("function", "large", 151), ("class", "S", 301)]
    if got != want:
        failures.append("limits")
        print(f"FAIL limits: got {got}, want {want}")

    print("check-sizes self-test:", "FAILED" if failures else "ok", f"({len(failures)} failures)")
    return 1 if failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="*")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--max-function", type=int, default=150)
    ap.add_argument("--max-class", type=int, default=300)
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    root = os.path.normpath(a.root)
    paths = a.paths or [os.path.join(root, p) for p in DEFAULT_PATHS if os.path.exists(os.path.join(root, p))]
    found = 0
    n_files = 0
    for path in files_under(paths):
        n_files += 1
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        shown = os.path.relpath(path, root) if path.startswith(root) else path
        for line, kind, name, n in offenders(text, a.max_function, a.max_class):
            limit = a.max_function if kind == "function" else a.max_class
            print(f"{shown}:{line} {kind} {name} {n} lines (limit {limit})")
            found += 1
    if found:
        print(f"check-sizes: {found} over the limits (function {a.max_function} lines, "
              f"class {a.max_class}) in {n_files} files")
        return 1
    print(f"check-sizes: ok ({n_files} files; function <= {a.max_function} lines, class <= {a.max_class})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
