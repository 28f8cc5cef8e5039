#!/usr/bin/env python3
"""Fails when the files of a crate import each other in a circle.

For each crate's src/, every file is a module; an edge runs from a file to each module its
code names (`use` paths and inline `crate::`, `super::`, `self::` and child-module paths,
test modules left out), resolved to the file that defines it. Each strongly connected
component of more than one file is printed with its edges, and the exit status is 1."""
import os
import re
import sys

TEST_MODULE = re.compile(r'#\[cfg\(test\)\]\s*mod\s+\w+\s*\{')


def without_tests(text):
    """The text without its inline `#[cfg(test)] mod … { … }` blocks and line comments."""
    out, i = [], 0
    while (m := TEST_MODULE.search(text, i)) is not None:
        out.append(text[i:m.start()])
        j, depth = m.end(), 1
        while depth and j < len(text):
            depth += {'{': 1, '}': -1}.get(text[j], 0)
            j += 1
        i = j
    out.append(text[i:])
    return re.sub(r'//.*', '', ''.join(out))


def modules(src):
    """Module path (tuple) → file, for every non-test file under src."""
    files = {}
    for folder, _, names in os.walk(src):
        for name in names:
            if not name.endswith('.rs') or name == 'tests.rs':
                continue
            path = os.path.join(folder, name)
            parts = os.path.relpath(path, src)[:-3].split(os.sep)
            if parts[-1] in ('mod', 'lib', 'main'):
                parts = parts[:-1]
            files[tuple(parts)] = path
    return files


def paths_named(text, module, files):
    """The module paths a file's code names, as lists of segments from the crate root."""
    named = []
    for use in re.finditer(r'\buse\s+([^;]+);', text):
        body = re.sub(r'\s+', '', re.sub(r'\s+as\s+\w+', '', use.group(1)))
        grouped = re.match(r'([\w:]+)::\{(.*)\}$', body)
        if grouped:
            named += [grouped.group(1) + '::' + re.sub(r'::\{.*', '', p)
                      for p in grouped.group(2).split(',') if p]
        else:
            named.append(body)
    named += re.findall(r'\b((?:crate|super|self)(?:::\w+)+)', text)
    named += [p for p in re.findall(r'(?<![:\w])(\w+(?:::\w+)+)', text)
              if module + (p.split('::')[0],) in files]
    resolved = []
    for path in named:
        parts = [p for p in path.split('::') if p and p != '*']
        if not parts:
            continue
        if parts[0] == 'crate':
            resolved.append(parts[1:])
        elif parts[0] in ('super', 'self'):
            base = list(module)
            while parts and parts[0] in ('super', 'self'):
                if parts.pop(0) == 'super':
                    base = base[:-1]
            resolved.append(base + parts)
        elif module + (parts[0],) in files:
            resolved.append(list(module) + parts)
    return resolved


def circles(src):
    files = modules(src)

    def owner(path):
        return next(tuple(path[:k]) for k in range(len(path), -1, -1) if tuple(path[:k]) in files)

    edges = {}
    for module, path in files.items():
        text = without_tests(open(path, encoding='utf-8').read())
        edges[module] = {owner(p) for p in paths_named(text, module, files)} - {module}
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append({m: sorted(edges[m] & set(component)) for m in component})

    sys.setrecursionlimit(10_000)
    for v in edges:
        if v not in index:
            visit(v)
    return found


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else '.'
    bad = 0
    for crate in sorted(os.listdir(root)):
        src = os.path.join(root, crate, 'src')
        if not os.path.isfile(os.path.join(root, crate, 'Cargo.toml')) or not os.path.isdir(src):
            continue
        for component in circles(src):
            bad += 1
            name = lambda m: '/'.join(m) or '(root)'
            print(f'{crate}: files importing each other in a circle:')
            for m, to in sorted(component.items()):
                print(f'    {name(m)} -> {", ".join(name(t) for t in to)}')
    print(f'{bad} import circles')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
