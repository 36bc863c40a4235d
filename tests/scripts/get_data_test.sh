#!/usr/bin/env bash
# scripts/get-data --from on a synthetic source list: installs and verifies every file (a *.gz
# target from a plain or a gzip'd source), keeps intact files, repairs a damaged one, refuses a
# file whose checksum is wrong, --check reports what is missing, and an `optional` line is skipped
# when its source lacks it. Usage: get_data_test.sh SRC
set -euo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
mkdir -p "$work/from/a" "$work/from/b"
printf '1,2,3\n4,5,6\n' > "$work/from/a/plain.csv"      # installed as a/plain.csv.gz
printf 'x y\n' > "$work/from/b/map.txt"
printf 'zipped\n' | gzip -n > "$work/from/b/z.csv.gz"  # already gzip'd at the source
sha() { sha256sum | cut -d' ' -f1; }
{
  echo "# path	sha256	url"
  printf 'a/plain.csv.gz\t%s\thttps://example.invalid/plain.csv\n' "$(sha < "$work/from/a/plain.csv")"
  printf 'b/map.txt\t%s\thttps://example.invalid/map.txt\n' "$(sha < "$work/from/b/map.txt")"
  printf 'b/z.csv.gz\t%s\thttps://example.invalid/z.csv\n' "$(printf 'zipped\n' | sha)"
} > "$work/sources.tsv"
export LHMP_DATA_SOURCES=$work/sources.tsv
gd="$src/scripts/get-data"
dest=$work/data

"$gd" --from "$work/from" --dest "$dest" --quiet || fail "first install"
[ "$(gzip -dc "$dest/a/plain.csv.gz")" = "$(cat "$work/from/a/plain.csv")" ] || fail "plain -> gz"
cmp -s "$dest/b/map.txt" "$work/from/b/map.txt" || fail "plain copy"
[ "$(gzip -dc "$dest/b/z.csv.gz")" = "zipped" ] || fail "gz copy"
"$gd" --check --dest "$dest" --quiet || fail "check after install"

# A damaged file: --check fails and names it; a rerun repairs it.
echo garbage > "$dest/b/map.txt"
if out=$("$gd" --check --dest "$dest" 2>&1); then fail "check passed on a damaged file"; fi
grep -q "b/map.txt: missing or damaged" <<< "$out" || fail "check did not name the file: $out"
out=$("$gd" --from "$work/from" --dest "$dest")
grep -q "3 of 3 files intact (1 new)" <<< "$out" || fail "repair: $out"
cmp -s "$dest/b/map.txt" "$work/from/b/map.txt" || fail "repaired content"

# A source whose bytes do not match: not installed, exit 1, no temporary file left behind.
rm "$dest/b/map.txt"
echo "tampered" > "$work/from/b/map.txt"
if out=$("$gd" --from "$work/from" --dest "$dest" 2>&1); then fail "accepted a wrong checksum"; fi
grep -q "b/map.txt: SHA-256 .*expected" <<< "$out" || fail "no checksum message: $out"
[ ! -e "$dest/b/map.txt" ] || fail "installed a wrong file"
[ -z "$(find "$dest" -name '*.part.*')" ] || fail "left a temporary file"

# An optional line: skipped without failing when the source lacks it (copy, --check), installed
# when the source has it, and its checksum still checked.
printf 'c/opt.csv\t%s\thttps://example.invalid/opt.csv\toptional\n' "$(printf 'o\n' | sha)" >> "$work/sources.tsv"
printf 'x y\n' > "$work/from/b/map.txt"  # undo the tampering above
out=$("$gd" --from "$work/from" --dest "$dest") || fail "a missing optional file failed the run: $out"
grep -q "3 of 4 files intact (1 new), 0 missing, 1 optional not installed" <<< "$out" || fail "optional skip: $out"
"$gd" --check --dest "$dest" --quiet || fail "--check failed on a missing optional file"
mkdir -p "$work/from/c" && printf 'o\n' > "$work/from/c/opt.csv"
out=$("$gd" --from "$work/from" --dest "$dest") || fail "optional install: $out"
grep -q "4 of 4 files intact (1 new), 0 missing$" <<< "$out" || fail "optional install: $out"
echo damaged > "$dest/c/opt.csv"
if "$gd" --check --dest "$dest" > /dev/null 2> "$work/err"; then fail "--check passed a damaged optional file"; fi
grep -q "c/opt.csv: missing or damaged" "$work/err" || fail "damaged optional not named"

# Bad arguments are refused with a message.
if "$gd" --from "$work/nowhere" --dest "$dest" 2> "$work/err"; then fail "missing --from folder"; fi
grep -q "no such folder" "$work/err" || fail "no message for a missing folder"

# The shipped list: three tab-separated fields a line (a fourth only as `optional`), unique paths,
# SHA-256 in hex, https URLs.
awk -F'\t' '!/^#/ && NF {
  if ((NF != 3 && !(NF == 4 && $4 == "optional")) || length($2) != 64 || $2 ~ /[^0-9a-f]/ || $3 !~ /^https:\/\// || seen[$1]++) { print "bad line " NR ": " $0; bad = 1 }
} END { exit bad }' "$src/scripts/data/sources.tsv" || fail "scripts/data/sources.tsv"
echo "get_data_test: 1 passed, 0 failed"
