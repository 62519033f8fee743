#!/usr/bin/env python3
"""Builds the Blender add-on's zip: come_motion/ with the Python binding vendored inside it
(come_motion/vendor/come) and, with --library, a copy of libcome.so beside the binding, so
Blender needs nothing else installed. Written to a temporary file, then renamed.

Usage: package_addon.py OUT.zip [--library libcome.so]
"""

import argparse
import os
import sys
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ADDON = HERE / "come_motion"
BINDING = HERE.parent / "python" / "src" / "come"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--library", type=Path, help="libcome.so to ship inside the add-on")
    args = parser.parse_args()
    if args.library is not None and not args.library.is_file():
        sys.exit(f"package_addon: --library {args.library}: no such file")
    entries = [(p, Path("come_motion") / p.relative_to(ADDON)) for p in sorted(ADDON.glob("*.py"))]
    entries += [(p, Path("come_motion/vendor/come") / p.name) for p in sorted(BINDING.glob("*.py"))]
    partial = args.out.with_name(args.out.name + ".partial")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
        for source, name in entries:
            archive.write(source, name.as_posix())
        archive.writestr("come_motion/vendor/__init__.py",
                         '"""The binding the add-on ships with (integrations/python)."""\n')
        if args.library is not None:
            archive.write(args.library.resolve(), "come_motion/vendor/come/lib/libcome.so")
    os.replace(partial, args.out)
    print(f"package_addon: wrote {args.out} ({len(entries)} files"
          f"{', libcome' if args.library else ''})")


if __name__ == "__main__":
    main()
