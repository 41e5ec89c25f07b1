#!/usr/bin/env bash
# The web build: the app for a browser, a static site in target/web/site (index.html, the
# .wasm and its JS glue; the default map is inside the .wasm). Serve it with
#   python3 -m http.server --bind 127.0.0.1 --directory target/web/site 8080
# Needs Debian's rustc-web, cargo-web, rust-web-src and lld-16 (Rust 1.96 with the
# standard library's source, built for wasm32 here) and wasm-bindgen-cli at the lock's
# wasm-bindgen version (.ci/run installs them all). Exits 3 when one is missing.
#
# One web build at a time: it holds target/web.lock (a second waits for the first and
# then finds the site built), unless NDFSCOPE_WEB_LOCKED says the caller holds it (.ci/run
# starts the build in the background under that lock).
#
#   scripts/web.sh [--profile web|web-check]
# `web` (the default) is the site to serve, in target/web/site; `web-check` the same code
# built faster, less optimised, for the browser test, in target/web/site-web-check
# (Cargo.toml, docs/web.md).
set -euo pipefail
cd "$(dirname "$0")/.."

profile=web
if [ "${1:-}" = "--profile" ] && [ -n "${2:-}" ]; then
    profile=$2
elif [ -n "${1:-}" ]; then
    echo "web.sh: usage: scripts/web.sh [--profile web|web-check]" >&2
    exit 2
fi
case "$profile" in
    web | web-check) ;;
    *) echo "web.sh: no profile $profile (web or web-check)" >&2; exit 2 ;;
esac

if [ -z "${NDFSCOPE_WEB_LOCKED:-}" ]; then
    mkdir -p target
    exec 9> target/web.lock
    if ! flock -n 9; then
        echo "web.sh: waiting for the web build already running" >&2
        flock 9
    fi
fi

if [ ! -f /usr/lib/rustlib/src/rust/library/std/Cargo.toml ]; then
    echo "web.sh: the standard library's source is missing (apt-get install rust-web-src)" >&2
    exit 3
fi
for tool in /usr/bin/cargo /usr/bin/rustc /usr/lib/llvm-16/bin/wasm-ld; do
    if [ ! -x "$tool" ]; then
        echo "web.sh: $tool is missing (apt-get install rustc-web cargo-web rust-web-src lld-16)" >&2
        exit 3
    fi
done
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print; exit }' Cargo.lock)
if ! command -v wasm-bindgen > /dev/null || [ "$(wasm-bindgen --version | awk '{print $2}')" != "$want" ]; then
    echo "web.sh: wasm-bindgen $want is missing (cargo install wasm-bindgen-cli --version $want --no-default-features)" >&2
    exit 3
fi

# Debian's toolchain (its std source builds for wasm32); RUSTC_BOOTSTRAP allows
# -Zbuild-std on a stable compiler. Its own target directory: the desktop build's stays.
# The profile `web` (Cargo.toml): the core's numerics optimised, the rest lightly. What
# a cargo that runs this (cargo test, tests/web.rs) sets for its own toolchain is unset.
env -u RUSTC -u RUSTDOC -u RUSTC_WRAPPER -u RUSTUP_TOOLCHAIN -u CARGO -u CARGO_TARGET_DIR \
    PATH=/usr/bin:$PATH RUSTC_BOOTSTRAP=1 \
    CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER=/usr/lib/llvm-16/bin/wasm-ld \
    /usr/bin/cargo build --locked --profile "$profile" --target wasm32-unknown-unknown \
    -Zbuild-std=std,panic_abort --bin ndfscope --target-dir target/web

site=target/web/site
if [ "$profile" != web ]; then site=target/web/site-$profile; fi
wasm_in="target/web/wasm32-unknown-unknown/$profile/ndfscope.wasm"
made_by="$(wasm-bindgen --version)"
# A site made from this .wasm, page and wasm-bindgen already (tests/web.rs runs this after
# .ci/run's own build): kept.
if [ -f "$site/ndfscope_bg.wasm" ] && [ "$site/ndfscope_bg.wasm" -nt "$wasm_in" ] \
    && cmp -s web/index.html "$site/index.html" \
    && [ "$(cat "$site/.made-by" 2> /dev/null)" = "$made_by" ]; then
    wasm="$site/ndfscope_bg.wasm"
    echo "web.sh: the site ($profile) in $site is up to date; ndfscope_bg.wasm $(stat -c %s "$wasm") bytes"
    exit 0
fi
rm -rf "$site.tmp"
mkdir -p "$site.tmp"
# Without the name section (function names for a debugger: a third of the file). wasm-opt
# -Os (binaryen) was measured and does not pay: docs/web.md.
wasm-bindgen --target web --no-typescript --remove-name-section --out-dir "$site.tmp" \
    "$wasm_in"
cp web/index.html "$site.tmp/"
echo "$made_by" > "$site.tmp/.made-by"
rm -rf "$site"
mv "$site.tmp" "$site"
wasm="$site/ndfscope_bg.wasm"
echo "web.sh: the site ($profile) is in $site; ndfscope_bg.wasm $(stat -c %s "$wasm") bytes, $(gzip -9 -c "$wasm" | wc -c) gzipped"
