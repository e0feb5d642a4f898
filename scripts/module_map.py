#!/usr/bin/env python3
"""The module map: which module's code includes which, checked one-way.

Modules are the folders under src/ listed in the top CMakeLists.txt's
`set(modules ...)`, bottom-up. A module's code may include only its own
headers and those of modules listed before it; its tests (its test/ folder)
may also include the modules its CMakeLists.txt names in TEST_DEPS.

  scripts/module_map.py --check       exit 1, one line per include that goes up,
                                      or when docs/architecture.md's table is stale
  scripts/module_map.py --markdown    the map as a table
  scripts/module_map.py --update-doc  writes that table into docs/architecture.md
  scripts/module_map.py --dot         the map for graphviz (dot -Tsvg)
"""
import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def modules_in_order():
    text = open(os.path.join(ROOT, 'CMakeLists.txt'), encoding='utf-8').read()
    m = re.search(r'set\(modules\b(.*?)\)', text, re.S)
    if not m:
        sys.exit('module_map: no set(modules ...) in CMakeLists.txt')
    body = '\n'.join(line.split('#', 1)[0] for line in m.group(1).splitlines())
    return body.split()


def test_deps(modules):
    """{module: set of modules named in its TEST_DEPS} (hindsight::<NAME> -> folder)."""
    names, deps = {}, {}
    for mod in modules:
        text = open(os.path.join(ROOT, 'src', mod, 'CMakeLists.txt'), encoding='utf-8').read()
        m = re.search(r'hindsight_module\(NAME\s+(\w+)', text)
        if m:
            names[m.group(1)] = mod
        t = re.search(r'TEST_DEPS((?:\s+hindsight::\w+)+)', text)
        deps[mod] = re.findall(r'hindsight::(\w+)', t.group(1)) if t else []
    return {mod: {names[n] for n in ns if n in names} for mod, ns in deps.items()}


def module_of(path, modules):
    """The module a src-relative path belongs to (longest folder prefix), or None."""
    best = None
    for mod in modules:
        if path.startswith(mod + '/') and (best is None or len(mod) > len(best)):
            best = mod
    return best


INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def scan(modules):
    """[(file, line, from_module, to_module, header)] for every include of another module."""
    edges = []
    src = os.path.join(ROOT, 'src')
    for mod in modules:
        top = os.path.join(src, mod)
        for folder, dirs, files in os.walk(top):
            rel_folder = os.path.relpath(folder, src).replace(os.sep, '/')
            # A nested module's files are its own, not the parent folder's.
            if module_of(rel_folder + '/', modules) != mod:
                continue
            for name in sorted(files):
                if not name.endswith(('.h', '.cc')):
                    continue
                path = os.path.join(folder, name)
                text = open(path, encoding='utf-8').read()
                for match in INCLUDE.finditer(text):
                    header = match.group(1)
                    to = module_of(header, modules)
                    if to is None or to == mod:
                        continue
                    line = text.count('\n', 0, match.start()) + 1
                    edges.append((os.path.relpath(path, ROOT), line, mod, to, header))
    return edges


BEGIN = '<!-- module-map:begin (scripts/module_map.py --markdown) -->'
END = '<!-- module-map:end -->'


def library_uses(modules, edges, rank):
    return {m: sorted({e[3] for e in edges if e[2] == m and '/test/' not in e[0]}, key=rank.get)
            for m in modules}


def markdown(modules, edges, rank):
    uses = library_uses(modules, edges, rank)
    test_uses = {m: sorted({e[3] for e in edges if e[2] == m and '/test/' in e[0]} - set(uses[m]),
                           key=rank.get) for m in modules}
    lines = ['| module | its code includes | its tests also include |', '|---|---|---|']
    for m in modules:
        lines.append(f'| `{m}` | {", ".join(uses[m]) or "-"} | {", ".join(test_uses[m]) or "-"} |')
    return '\n'.join(lines) + '\n'


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument('--check', action='store_true')
    group.add_argument('--markdown', action='store_true')
    group.add_argument('--dot', action='store_true')
    group.add_argument('--update-doc', action='store_true')
    args = parser.parse_args()
    modules = modules_in_order()
    for mod in modules:
        if not os.path.isdir(os.path.join(ROOT, 'src', mod)):
            sys.exit(f'module_map: module {mod} of CMakeLists.txt has no folder src/{mod}')
    rank = {m: i for i, m in enumerate(modules)}
    edges = scan(modules)
    table = markdown(modules, edges, rank)
    doc_path = os.path.join(ROOT, 'docs', 'architecture.md')
    doc = open(doc_path, encoding='utf-8').read()
    begin = doc.index(BEGIN) + len(BEGIN)
    end = doc.index(END)
    fresh = doc[:begin] + '\n' + table + doc[end:]
    if args.update_doc:
        open(doc_path, 'w', encoding='utf-8').write(fresh)
        return 0
    if args.check:
        allowed = test_deps(modules)
        up = [e for e in edges if rank[e[3]] > rank[e[2]]
              and not ('/test/' in e[0] and e[3] in allowed[e[2]])]
        for path, line, mod, to, header in up:
            print(f'{path}:{line}: includes "{header}": module {to} is not below module {mod}')
        deps = {(e[2], e[3]) for e in edges}
        test_up = ({(e[2], e[3]) for e in edges if rank[e[3]] > rank[e[2]]}
                   - {(e[2], e[3]) for e in up})
        print(f'module_map: {len(modules)} modules, {len(deps)} module dependencies, '
              f'{len(edges)} includes across modules, {len(up)} going up'
              + (f' ({len(test_up)} test-only dependencies on later modules, each in TEST_DEPS: '
                 + ', '.join(f'{a} -> {b}' for a, b in sorted(test_up)) + ')' if test_up else ''))
        stale = fresh != doc
        if stale:
            print('module_map: docs/architecture.md\'s module map is stale: run '
                  'scripts/module_map.py --update-doc')
        return 1 if up or stale else 0
    if args.markdown:
        print(table, end='')
        return 0
    uses = library_uses(modules, edges, rank)  # --dot
    print('digraph modules {\n  rankdir=BT; node [shape=box, fontname="sans-serif"];')
    for m in modules:
        for to in uses[m]:
            print(f'  "{m}" -> "{to}";')
    print('}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
