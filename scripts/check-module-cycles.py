#!/usr/bin/env python3
"""Fails when the modules of a crate import each other in a cycle.

The check is layered: inside every module, its child modules (each counted with everything
below it) must form a DAG under `use crate::…`, `crate::…`, `super::…` and `self::…` paths.
So `sim`'s flight → scene → render order, or `outdoor::language`'s rooms, is enforced at every
level, not only between leaf files. A child using its parent's own items (or a parent its
child's) is no cycle: that is how a module and its submodules are meant to meet.

Each crate root is checked on its own: `agent/src/lib.rs`, `sim/src/lib.rs`,
`headless-tests/src/lib.rs`, and every binary under `*/src/bin/`. Test-only files (`tests.rs`,
`*_tests.rs`, `tests/…` inside `src`) are left out: a test may reach across rooms.

Usage: scripts/check-module-cycles.py [ROOT]   (ROOT defaults to the repository)
"""
import os
import re
import sys
from collections import defaultdict

ROOT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")

MOD_DECL = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+([a-z_][a-z0-9_]*)\s*;", re.M)
PATH_ATTR = re.compile(r"#\[path\s*=\s*\"([^\"]+)\"\]\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+([a-z_0-9]+)\s*;")
USE_STMT = re.compile(r"\buse\s+((?:crate|super|self)\b[^;]*);", re.S)
INLINE_PATH = re.compile(r"\b((?:crate|super|self)(?:::[A-Za-z_][A-Za-z0-9_]*)+)")


def strip(src):
    """Source with comments, strings and char literals blanked, so only code is searched."""
    out, i, n = [], 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
        elif src.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if src.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif src.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
            out.append(" ")
        elif c == "r" and re.match(r'r#*"', src[i:i + 8]) and not (i and (src[i - 1].isalnum() or src[i - 1] == "_")):
            hashes = re.match(r'r(#*)"', src[i:]).group(1)
            j = src.find('"' + hashes, i + len(hashes) + 2)
            i = n if j < 0 else j + 1 + len(hashes)
            out.append('""')
        elif c == '"':
            i += 1
            while i < n and src[i] != '"':
                i += 2 if src[i] == "\\" else 1
            i += 1
            out.append('""')
        elif c == "'" and re.match(r"'(?:\\[^']{1,10}|[^'\\])'", src[i:i + 14]):
            m = re.match(r"'(?:\\[^']{1,10}|[^'\\])'", src[i:i + 14])
            i += len(m.group(0))
            out.append("' '")
        else:
            out.append(c)
            i += 1
    return "".join(out)


def is_test_file(path):
    parts = path.split(os.sep)
    name = os.path.basename(path)
    return name == "tests.rs" or name.endswith("_tests.rs") or "tests" in parts[:-1]


def collect(root_file):
    """Maps module path (tuple) -> file, following `mod x;` declarations from the crate root."""
    modules = {}

    def visit(path, file, is_dir_owner):
        modules[path] = file
        src = strip(open(file, encoding="utf-8").read())
        base = os.path.dirname(file) if is_dir_owner else os.path.splitext(file)[0]
        explicit = {}
        for target, name in PATH_ATTR.findall(src):
            explicit[name] = os.path.normpath(os.path.join(os.path.dirname(file), target))
        for name in MOD_DECL.findall(src):
            if name in explicit:
                child = explicit[name]
                visit(path + (name,), child, os.path.basename(child) == "mod.rs")
                continue
            flat = os.path.join(base, name + ".rs")
            nested = os.path.join(base, name, "mod.rs")
            if os.path.exists(flat):
                visit(path + (name,), flat, False)
            elif os.path.exists(nested):
                visit(path + (name,), nested, True)

    visit((), root_file, True)
    return modules


def expand_use(tree):
    """`crate::a::{b, c::d as e, self}` -> [crate::a::b, crate::a::c::d, crate::a]."""
    tree = re.sub(r"\s+as\s+[A-Za-z_][A-Za-z0-9_]*", "", tree)
    tree = re.sub(r"\s+", "", tree)
    out = []

    def walk(prefix, rest):
        if "{" not in rest:
            out.append(prefix + rest)
            return
        head, _, body = rest.partition("{")
        body = body[: body.rfind("}")]
        for part in split_top(body):
            walk(prefix + head, part)

    walk("", tree)
    cleaned = []
    for p in out:
        p = re.sub(r"::(self|\*)$", "", p).rstrip(":")
        if p:
            cleaned.append(p)
    return cleaned


def split_top(s):
    parts, depth, cur = [], 0, ""
    for ch in s:
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    if cur:
        parts.append(cur)
    return parts


def resolve(path_str, here, modules):
    """The deepest known module a `crate::`/`super::`/`self::` path names, or None."""
    segs = path_str.split("::")
    if segs[0] == "crate":
        base, segs = (), segs[1:]
    elif segs[0] in ("super", "self"):
        base = here
        while segs and segs[0] in ("super", "self"):
            if segs[0] == "super":
                base = base[:-1]
            segs = segs[1:]
    else:
        return None
    target = base
    for s in segs:
        if target + (s,) in modules:
            target = target + (s,)
        else:
            break
    return target


def edges_of(modules):
    edges = defaultdict(set)
    for mod, file in modules.items():
        if is_test_file(file):
            continue
        src = strip(open(file, encoding="utf-8").read())
        # `#[cfg(test)] mod tests { … }` written inline: drop from the marker on.
        cut = re.search(r"#\[cfg\(test\)\]\s*(?:pub\s+)?mod\s+\w+\s*\{", src)
        if cut:
            src = src[: cut.start()]
        paths = []
        for tree in USE_STMT.findall(src):
            paths.extend(expand_use(tree))
        paths.extend(INLINE_PATH.findall(src))
        for p in paths:
            target = resolve(p, mod, modules)
            if target is not None and target != mod:
                edges[mod].add(target)
    return edges


def cycles(modules, edges):
    """Per parent module, the strongly connected groups (size > 1) of its children."""
    level = defaultdict(lambda: defaultdict(set))
    for a, targets in edges.items():
        for b in targets:
            n = 0
            while n < min(len(a), len(b)) and a[n] == b[n]:
                n += 1
            if n == len(a) or n == len(b):
                continue  # one is the other's ancestor
            parent = a[:n]
            level[parent][a[n]].add(b[n])
    found = []
    for parent, graph in level.items():
        for group in tarjan(graph):
            if len(group) > 1:
                found.append((parent, sorted(group), graph))
    return found


def tarjan(graph):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]
    nodes = set(graph) | {v for vs in graph.values() for v in vs}

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            out.append(group)

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            strong(v)
    return out


def crate_roots(root):
    roots = []
    for crate in ("agent", "sim", "headless-tests"):
        lib = os.path.join(root, crate, "src", "lib.rs")
        if os.path.exists(lib):
            roots.append((f"{crate} (lib)", lib))
        bin_dir = os.path.join(root, crate, "src", "bin")
        if os.path.isdir(bin_dir):
            for entry in sorted(os.listdir(bin_dir)):
                main = os.path.join(bin_dir, entry, "main.rs")
                if os.path.exists(main):
                    roots.append((f"{crate} (bin {entry})", main))
                elif entry.endswith(".rs"):
                    roots.append((f"{crate} (bin {entry[:-3]})", os.path.join(bin_dir, entry)))
    return roots


def main():
    failed = False
    for name, root_file in crate_roots(ROOT):
        modules = collect(root_file)
        for parent, group, graph in cycles(modules, edges_of(modules)):
            failed = True
            where = "::".join(parent) or "crate root"
            links = [f"{a} -> {b}" for a in group for b in sorted(graph.get(a, ())) if b in group]
            print(f"{name}: import cycle among the children of {where}: {', '.join(group)}")
            print(f"    {'; '.join(links)}")
    if failed:
        print("module import cycles found: move the shared items into a leaf module both can use", file=sys.stderr)
        sys.exit(1)
    print("no module import cycles")


if __name__ == "__main__":
    main()
