#!/usr/bin/env bash
# Fetches the Middlebury 2006 "Aloe" stereo pair with its ground truth (aloeL.jpg, aloeR.jpg,
# aloeGT.png) from Debian's opencv-doc package, for the depth benchmark and the matcher's tests.
#   scripts/fetch_aloe.sh [ROOT]
# ROOT defaults to the repository's .ws/. The package (95 MB) is downloaded once into
# ROOT/cache/ (kept, so later runs do not download again) and only the three files are extracted,
# into ROOT/data/aloe/. Nothing is installed: apt-get download needs no root and no lock, only
# the package lists (apt-get update). Idempotent; prints the data folder on success.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ROOT="${1:-$REPO/.ws}"
CACHE="$ROOT/cache"
DEST="$ROOT/data/aloe"
FILES=(aloeL.jpg aloeR.jpg aloeGT.png)
MEMBER_DIR=./usr/share/doc/opencv-doc/examples/data

log() { printf '[fetch_aloe] %s\n' "$*" >&2; }
die() { printf '[fetch_aloe] error: %s\n' "$*" >&2; exit 1; }

have_all() {
  local f
  for f in "${FILES[@]}"; do [ -s "$DEST/$f" ] || return 1; done
}

if have_all; then
  echo "$DEST"
  exit 0
fi

mkdir -p "$CACHE" "$DEST"
deb=$(ls "$CACHE"/opencv-doc_*_all.deb 2>/dev/null | head -n 1 || true)
if [ -z "$deb" ]; then
  log "downloading opencv-doc (about 95 MB) into $CACHE (once)"
  # Into a temporary name first: an interrupted download must not look like a cached one.
  tmp=$(mktemp -d "$CACHE/download.XXXXXX")
  # apt downloads as its sandbox user _apt when run as root: let it write there.
  chmod 0777 "$tmp"
  (cd "$tmp" && apt-get download -qq opencv-doc) ||
    { rm -rf "$tmp"; die "apt-get download opencv-doc failed (run apt-get update first?)"; }
  mv "$tmp"/opencv-doc_*_all.deb "$CACHE"/
  rm -rf "$tmp"
  deb=$(ls "$CACHE"/opencv-doc_*_all.deb | head -n 1)
fi

members=()
for f in "${FILES[@]}"; do members+=("$MEMBER_DIR/$f"); done
unpack=$(mktemp -d "$CACHE/unpack.XXXXXX")
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$unpack" "${members[@]}" ||
  { rm -rf "$unpack"; die "could not extract ${FILES[*]} from $deb"; }
for f in "${FILES[@]}"; do mv "$unpack/$MEMBER_DIR/$f" "$DEST/$f"; done
rm -rf "$unpack"
have_all || die "extraction from $deb left files missing in $DEST"
log "Aloe pair in $DEST"
echo "$DEST"
