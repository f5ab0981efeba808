#!/usr/bin/env python3
"""Files per crate and the import cycles between the files of one crate: which module names
which (`use crate::a::...`, `use super::...`, `crate::a::b` paths), then the strongly connected
components of that graph with more than one module. Usage: tools/import-cycles.py [ROOT]"""
import os, re, sys

root = sys.argv[1] if len(sys.argv) > 1 else '.'

def module_of(src_dir, path):
    rel = os.path.relpath(path, src_dir)[:-3].split(os.sep)
    if rel[-1] in ('lib', 'main', 'mod'):
        rel = rel[:-1]
    return '::'.join(rel) or 'crate'

def crates():
    for base in ('crates', 'tools'):
        top = os.path.join(root, base)
        dirs = [top] if base == 'tools' else [os.path.join(top, d) for d in sorted(os.listdir(top))]
        for d in dirs:
            src = os.path.join(d, 'src')
            if os.path.isdir(src):
                yield os.path.basename(d), src

for name, src in crates():
    files = []
    for dp, _, fs in os.walk(src):
        files += [os.path.join(dp, f) for f in fs if f.endswith('.rs')]
    mods = {module_of(src, f): f for f in files}
    edges = {m: set() for m in mods}
    for m, f in mods.items():
        text = open(f).read()
        text = text[:text.find('#[cfg(test)]')] if '#[cfg(test)]' in text else text
        # Comments (doc links among them) are not imports.
        text = re.sub(r'//[^\n]*', '', text)
        parent = m.rsplit('::', 1)[0] if '::' in m else 'crate'
        for path in re.findall(r'\bcrate::([\w:]+)', text):
            parts = path.split('::')
            for k in range(len(parts), 0, -1):
                cand = '::'.join(parts[:k])
                if cand in mods and cand != m:
                    edges[m].add(cand); break
        for path in re.findall(r'\bsuper::([\w:]+)', text):
            parts = path.split('::')
            base = [] if parent == 'crate' else parent.split('::')
            for k in range(len(parts), 0, -1):
                cand = '::'.join(base + parts[:k])
                if cand in mods and cand != m:
                    edges[m].add(cand); break
    # Tarjan's strongly connected components.
    index, low, stack, on, sccs, i = {}, {}, [], set(), [], [0]
    def visit(v):
        index[v] = low[v] = i[0]; i[0] += 1; stack.append(v); on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w); low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop(); on.discard(w); comp.append(w)
                if w == v: break
            if len(comp) > 1: sccs.append(sorted(comp))
    sys.setrecursionlimit(10000)
    for v in edges:
        if v not in index: visit(v)
    print(f'{name}: {len(files)} files; cycles: {sccs if sccs else "none"}')
