#!/usr/bin/env bash
# Builds the release artefacts of graspidx into DIR (default: dist/):
#   scripts/build-wheel.sh [DIR]
# - the sdist, graspidx-VERSION.tar.gz, and from it (so the sdist is known to be complete)
# - one abi3 wheel for this platform, graspidx-VERSION-cp310-abi3-PLATFORM.whl, for every
#   CPython from 3.10 on (pyo3's abi3-py310), the extension stripped ([tool.maturin] strip).
#   On Linux it is linked with zig against glibc 2.17 (maturin --zig --compatibility
#   manylinux2014), so it installs on any manylinux2014 system whatever this one's glibc.
# Then checks the wheel: `auditwheel show` must find it consistent with a tag no newer
# than manylinux_2_28 (and no newer than its file name claims), its tags must be abi3, its
# .dist-info/licenses must hold LICENSE-MIT and LICENSE-APACHE, and the extension must be
# stripped; the sdist must hold both licences. maturin's own warnings fail the build.
# Uses .venv/bin/{maturin,auditwheel,python} when there (scripts/test.sh installs
# them), else those on PATH; zig from the ziglang package (pip install ziglang). Cargo's
# output goes to target/wheel (CARGO_TARGET_DIR overrides it), away from target/release.
# Prints each step; exits non-zero at the first failure.
set -euo pipefail

out="${1:-dist}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
cd "$(dirname "$0")/.."
repo="$PWD"

tool() {  # tool NAME: .venv/bin/NAME, else NAME on PATH
    if [ -x "$repo/.venv/bin/$1" ]; then
        echo "$repo/.venv/bin/$1"
    elif command -v "$1" >/dev/null 2>&1; then
        command -v "$1"
    else
        echo "error: build-wheel: $1 not found (in .venv/bin or on PATH): pip install $2" >&2
        return 1
    fi
}
maturin="$(tool maturin "'maturin>=1.9,<2'")"
auditwheel="$(tool auditwheel auditwheel)"
python="$(tool python3 python)"
# maturin --zig runs `python -m ziglang` with the python on PATH (or a zig on PATH).
export PATH="$(dirname "$python"):$PATH"
target_dir="${CARGO_TARGET_DIR:-$repo/target/wheel}"

secs() { date +%s; }
t_start="$(secs)"
echo "== build-wheel: graspidx $("$maturin" --version | sed 's/^maturin/with maturin/') into $out"

echo "== check the tools: zig (for the manylinux link) and auditwheel"
if ! "$python" -m ziglang version >/dev/null 2>&1 && ! command -v zig >/dev/null 2>&1; then
    echo "error: build-wheel: no zig: pip install ziglang (into $(dirname "$python"))" >&2
    exit 1
fi
echo "zig $("$python" -m ziglang version 2>/dev/null || zig version)," \
     "$("$auditwheel" --version | head -n 1 | cut -d' ' -f1-2)"

echo "== remove earlier graspidx artefacts from $out"
rm -fv "$out"/graspidx-*.whl "$out"/graspidx-*.tar.gz

compat=()
if [ "$(uname -s)" = Linux ]; then
    compat=(--zig --compatibility manylinux2014)
fi
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
echo "== maturin build --sdist --release --locked ${compat[*]} --out $out" \
     "(target dir $target_dir; a full release build: minutes)"
"$maturin" build --sdist --release --locked "${compat[@]}" \
    --target-dir "$target_dir" --out "$out" 2>&1 | tee "$log"
# maturin's warnings ("Warning: ...") and cargo's about the manifests: metadata to fix.
if grep -E 'Warning|warning: unused manifest key' "$log" >&2; then
    echo "error: build-wheel: maturin or cargo warned (the lines above): fix the metadata" >&2
    exit 1
fi
t_built="$(secs)"

shopt -s nullglob
wheels=("$out"/graspidx-*.whl)
sdists=("$out"/graspidx-*.tar.gz)
shopt -u nullglob
if [ "${#wheels[@]}" -ne 1 ] || [ "${#sdists[@]}" -ne 1 ]; then
    echo "error: build-wheel: expected one wheel and one sdist in $out, got:" \
         "${wheels[*]:-no wheel} ${sdists[*]:-no sdist}" >&2
    exit 1
fi
wheel="${wheels[0]}"
sdist="${sdists[0]}"

echo "== auditwheel show $(basename "$wheel")"
audit="$("$auditwheel" show "$wheel" 2>&1)" || { echo "$audit" >&2; exit 1; }
echo "$audit"

echo "== check the wheel: tags (abi3, manylinux <= 2_28), licences, stripped extension"
"$python" - "$wheel" "$sdist" "$audit" <<'EOF'
import re
import struct
import sys
import tarfile
import zipfile

wheel, sdist, audit = sys.argv[1], sys.argv[2], sys.argv[3]
errors = []
# The file name: name-version-python-abi-platform.whl
name = wheel.rsplit("/", 1)[-1][: -len(".whl")]
_, _, py_tag, abi_tag, plat_tag = name.split("-")
print(f"file name tags: python {py_tag}, abi {abi_tag}, platform {plat_tag}")
if abi_tag != "abi3" or py_tag != "cp310":
    errors.append(f"not a cp310-abi3 wheel (python {py_tag}, abi {abi_tag})")


def glibc(tag):
    """(major, minor) of a manylinux tag; None for another platform (macOS, Windows)."""
    if tag.startswith("manylinux2014"):
        return (2, 17)
    m = re.match(r"manylinux_(\d+)_(\d+)_", tag)
    return (int(m.group(1)), int(m.group(2))) if m else None


LIMIT = (2, 28)
if plat_tag.startswith("linux"):
    errors.append(f"platform tag {plat_tag}: not a manylinux tag (PyPI refuses it)")
claimed = [g for g in (glibc(t) for t in plat_tag.split(".")) if g]
if claimed and min(claimed) > LIMIT:
    errors.append(f"file name claims glibc {min(claimed)}, newer than manylinux_2_28")
if plat_tag.startswith("manylinux") or plat_tag.startswith("linux"):
    m = re.search(r'consistent with\s+the following platform tag:\s+"([^"]+)"', audit)
    if not m:
        errors.append("auditwheel show named no platform tag")
    else:
        found = glibc(m.group(1) + "_")
        print(f"auditwheel: consistent with {m.group(1)} (glibc {found})")
        if found is None or found > LIMIT:
            errors.append(f"auditwheel tag {m.group(1)} is newer than manylinux_2_28")
        elif claimed and found > min(claimed):
            errors.append(f"auditwheel tag {m.group(1)} is newer than the file name's "
                          f"{plat_tag}")

with zipfile.ZipFile(wheel) as z:
    names = z.namelist()
    tags = [line.split(":", 1)[1].strip() for line in
            z.read(next(n for n in names if n.endswith(".dist-info/WHEEL"))).decode()
            .splitlines() if line.startswith("Tag:")]
    print(f"WHEEL tags: {', '.join(tags)}")
    if not tags or any(t.split("-")[1] != "abi3" for t in tags):
        errors.append(f"WHEEL tags {tags} are not all abi3")
    for lic in ("LICENSE-MIT", "LICENSE-APACHE"):
        if not any(n.endswith(f".dist-info/licenses/{lic}") for n in names):
            errors.append(f"the wheel has no .dist-info/licenses/{lic}")
    exts = [n for n in names if re.search(r"graspidx/_core[^/]*\.(so|pyd)$", n)]
    if len(exts) != 1:
        errors.append(f"expected one graspidx/_core extension in the wheel, got {exts}")
    for ext in exts:
        data = z.read(ext)
        print(f"extension {ext}: {len(data)} bytes ({len(data) / 2**20:.2f} MiB)")
        if data[:4] == b"\x7fELF" and data[4] == 2 and data[5] == 1:  # ELF64, little-endian
            shoff, = struct.unpack_from("<Q", data, 0x28)
            shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
            sections = [struct.unpack_from("<IIQQQQ", data, shoff + i * shentsize)
                        for i in range(shnum)]
            strtab_off, strtab_size = sections[shstrndx][4], sections[shstrndx][5]
            strtab = data[strtab_off:strtab_off + strtab_size]
            secnames = {strtab[s[0]:strtab.index(b"\0", s[0])].decode() for s in sections}
            debug = sorted(s for s in secnames if s == ".symtab" or s.startswith(".debug"))
            if debug:
                errors.append(f"{ext} is not stripped: it has {', '.join(debug)}")
            else:
                print(f"extension {ext}: stripped (no .symtab, no .debug_* sections)")
with tarfile.open(sdist) as t:
    members = t.getnames()
top = members[0].split("/")[0]
for lic in ("LICENSE-MIT", "LICENSE-APACHE"):
    if f"{top}/{lic}" not in members:
        errors.append(f"the sdist has no {top}/{lic}")
print(f"sdist {top}: {len(members)} entries")
if errors:
    for e in errors:
        print(f"error: build-wheel: {e}", file=sys.stderr)
    sys.exit(1)
EOF

t_end="$(secs)"
echo "== built in $((t_built - t_start)) s, checked in $((t_end - t_built)) s:"
ls -l "$wheel" "$sdist"
