"""Functions longer than a limit (default 150 lines) in the repository's Rust and Python files,
longest first: `python3 tools/long_functions.py [ROOT] [LIMIT]`.

A rough count: a Rust function from its `fn` line to its closing brace (braces counted outside
strings, characters and `//` comments), a Python one from its `def` to its last line indented
deeper. Folders named target and .git are not read.
"""
import re, sys, os
# rough: a line starting with optional pub/async/const/unsafe + fn NAME; length = until the matching brace
pat = re.compile(r'^\s*(pub(\([^)]*\))?\s+)?(const\s+|async\s+|unsafe\s+|extern\s+"C"\s+)*fn\s+(\w+)')
res = []
root_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
for root, dirs, files in os.walk(root_dir):
    dirs[:] = [d for d in dirs if d not in ('target', '.git', 'python-venv')]
    for f in files:
        p = os.path.join(root, f)
        if f.endswith('.rs'):
            lines = open(p, encoding='utf-8', errors='replace').read().split('\n')
            i = 0
            while i < len(lines):
                m = pat.match(lines[i])
                if m:
                    depth = 0; started = False; j = i
                    while j < len(lines):
                        s = re.sub(r'"(\\.|[^"\\])*"', '""', lines[j]); s = re.sub(r"'(\\.|[^'\\])'", "''", s); s = s.split('//')[0]
                        for c in s:
                            if c == '{': depth += 1; started = True
                            elif c == '}': depth -= 1
                        if (started and depth <= 0) or (not started and s.rstrip().endswith(';')): break
                        j += 1
                    res.append((j - i + 1, p, i + 1, m.group(4)))
                i += 1
        elif f.endswith('.py'):
            lines = open(p, encoding='utf-8', errors='replace').read().split('\n')
            for i, l in enumerate(lines):
                m = re.match(r'^(\s*)(async\s+)?def\s+(\w+)', l)
                if m:
                    ind = len(m.group(1)); j = i + 1; last = i
                    while j < len(lines):
                        t = lines[j]
                        if t.strip():
                            if len(t) - len(t.lstrip()) <= ind and not t.lstrip().startswith((')', ']')): break
                            last = j
                        j += 1
                    res.append((last - i + 1, p, i + 1, m.group(3)))
lim = int(sys.argv[2]) if len(sys.argv) > 2 else 150
for n, p, l, name in sorted(res, reverse=True):
    if n > lim: print(n, os.path.relpath(p, root_dir), l, name)
