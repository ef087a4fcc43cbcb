# Sourced by scripts/setup, scripts/test-sanitize and scripts/fuzz: a compiler cache where
# ccache is installed (scripts/setup installs it). Sets `launcher` to the CMake flags that put it
# in front of the compilers; paths are taken relative to the checkout (CCACHE_BASEDIR), so a
# fresh clone in another folder hits the cache that an earlier build filled. Without ccache,
# `launcher` is empty and the builds are as before.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
