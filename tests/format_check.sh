#!/usr/bin/env bash
# Every tracked C++ file is as .clang-format writes it (one style throughout). Skipped (77) when
# clang-format or the git checkout is missing (a source tarball); tools/install-deps installs
# clang-format. Fix a failure with: git ls-files '*.cc' '*.h' | xargs clang-format -i
set -uo pipefail
cd "$SOURCE" || exit 1
if ! command -v clang-format >/dev/null; then
  echo "format_check: clang-format not found; skipped" >&2
  exit 77
fi
if ! files=$(git ls-files '*.cc' '*.h' 2>/dev/null) || [ -z "$files" ]; then
  echo "format_check: not a git checkout; skipped" >&2
  exit 77
fi
# --Werror: a file that would change is an error, named with its first differing line.
if ! echo "$files" | xargs clang-format --dry-run --Werror; then
  echo "format_check: the files above differ from .clang-format's layout" >&2
  exit 1
fi
echo "format_check: $(echo "$files" | wc -l) files as .clang-format writes them"
