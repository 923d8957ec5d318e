#!/usr/bin/env python3
"""Which module may include which (docs/architecture.md, "Include directions").

Every `#include "tactex/<module>/..."` in include/tactex/<m>/ and src/<m>/ must name <m> itself
or a module that <m> may depend on, and a private header (`#include "<module>/..."`, which
lives in src/<module>/) may be included only from its own module. A wrong include fails here,
naming the file, the line and the rule. Run by ctest with the repository's root as argument.
"""
import pathlib
import re
import sys

# The modules, lowest first; each may include the ones listed (and itself).
ALLOWED = {
    "common": set(),
    "geometry": {"common"},
    "model": {"common", "geometry"},
    "belief": {"common", "geometry"},
    "estimation": {"common", "geometry", "model", "belief"},
    "planning": {"common", "geometry", "model", "belief", "estimation"},
    "world": {"common", "geometry", "model", "estimation"},
    "io": {"common", "geometry", "model", "belief", "estimation", "planning"},
    "experiment": {"common", "geometry", "model", "belief", "estimation", "planning", "world",
                   "io"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/([^"]+)"')


def violations(root):
    found = []
    for module in ALLOWED:
        for folder in (root / "include" / "tactex" / module, root / "src" / module):
            if not folder.is_dir():
                continue
            for path in sorted(folder.rglob("*")):
                if path.suffix not in (".h", ".cc"):
                    continue
                for number, line in enumerate(path.read_text().splitlines(), 1):
                    match = INCLUDE.match(line)
                    if not match:
                        continue
                    first, rest = match.groups()
                    where = f"{path.relative_to(root)}:{number}"
                    if first == "tactex":
                        target = rest.split("/", 1)[0]
                        if target not in ALLOWED:
                            found.append(f"{where}: includes tactex/{target}/, not a module")
                        elif target != module and target not in ALLOWED[module]:
                            found.append(f"{where}: {module}/ may not include {target}/ "
                                         f"(it may include {', '.join(sorted(ALLOWED[module])) or 'nothing'})")
                    elif first in ALLOWED and first != module:
                        found.append(f"{where}: includes {first}/{rest}, a private header of "
                                     f"{first}/ (private headers serve their own module)")
    return found


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    if not (root / "include" / "tactex").is_dir():
        print(f"{root}: not the tactex repository")
        return 1
    missing = sorted(p.name for p in (root / "include" / "tactex").iterdir()
                     if p.is_dir() and p.name not in ALLOWED)
    found = violations(root)
    found += [f"include/tactex/{m}/: a module without a rule here" for m in missing]
    for line in found:
        print(line)
    print(f"{0 if found else 1} passed, {1 if found else 0} failed")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
