#!/usr/bin/env python3
"""Import cycles between the modules of each crate: prints every cycle, exits 1 if any.

A module A depends on module B when A's file names `crate::B` (in a `use` or a path) or, from
a nested module, `super::B`; the dependency is on B's top-level module (`crate::plan::search`
counts as `plan`, except inside `plan` itself, where it counts as `plan::search`). Modules are
files: `src/x.rs` or `src/x/mod.rs` is `x`, `src/x/y.rs` is `x::y`. A module's own children
are not dependencies of it (a parent declares them). Test modules (`#[cfg(test)] mod ...`
to the end of a file) are left out.

Usage: tools/import-cycles.py [CRATES_DIR]   (default: crates)
"""
import os
import re
import sys


def module_name(src, path):
    rel = os.path.relpath(path, src)[:-3]
    parts = rel.split(os.sep)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return "::".join(parts)


def code_of(path):
    text = open(path, encoding="utf-8").read()
    cut = re.search(r"^#\[cfg\(test\)\]\s*\n\s*mod \w+\s*\{", text, re.M)
    text = text[: cut.start()] if cut else text
    return re.sub(r"//[^\n]*", "", text)


def targets(module, code, modules):
    """The modules that `module` names."""
    found = set()
    names = re.findall(r"\b(crate|super)((?:::\w+)+)", code)
    braces = re.findall(r"\b(crate|super)::\{([^}]*)\}", code)
    for root, rest in braces:
        for item in rest.split(","):
            item = item.strip().split(" ")[0]
            if item:
                names.append((root, "::" + item))
    here = module.split("::") if module else []
    for root, rest in names:
        path = [p for p in rest.split("::") if p]
        base = [] if root == "crate" else here[:-1]
        full = base + path
        # The longest known module that is a prefix of the path.
        best = None
        for k in range(len(full), 0, -1):
            cand = "::".join(full[:k])
            if cand in modules:
                best = cand
                break
        if best is None or best == module or best.startswith(module + "::") and module:
            continue
        found.add(best)
    return found


def collapse(module, target):
    """A dependency as the graph counts it: on the target's top-level module, or deeper when
    both lie in the same top-level module."""
    m, t = module.split("::"), target.split("::")
    k = 0
    while k < min(len(m), len(t)) and m[k] == t[k]:
        k += 1
    return "::".join(t[: k + 1])


def cycles(graph):
    index, low, stack, on, out, n = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "crates"
    found = False
    for crate in sorted(os.listdir(root)):
        src = os.path.join(root, crate, "src")
        if not os.path.isdir(src):
            continue
        files = {}
        for d, _, fs in os.walk(src):
            for f in fs:
                if f.endswith(".rs"):
                    p = os.path.join(d, f)
                    files[module_name(src, p)] = p
        modules = set(files)
        graph = {}
        for m, p in files.items():
            deps = {collapse(m, t) for t in targets(m, code_of(p), modules)}
            graph[m] = {d for d in deps if d != m and not m.startswith(d + "::")}
        for comp in cycles(graph):
            found = True
            print(f"{crate}: cycle of {len(comp)} modules: {', '.join(comp)}")
    if not found:
        print("no import cycle")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
