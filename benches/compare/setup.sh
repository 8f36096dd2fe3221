# Sourced by run.sh and robots.sh (from the repository's root): the Python environment with
# Pinocchio and MuJoCo from PyPI in target/compare-venv, the paths of their wheels' headers and
# libraries (PIN, MJ), and `pinocchio_build PROGRAM` (benches/compare/PROGRAM.cpp compiled
# against Pinocchio's headers at -O3 into $OUT/PROGRAM).
OUT=target/compare
VENV=target/compare-venv
mkdir -p "$OUT"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install --quiet pin==4.1.0 mujoco==4.0.1 cmeel-eigen cmeel-urdfdom-headers
SITE=$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
PIN="$SITE/cmeel.prefix"
MJ="$SITE/mujoco"

# Pinocchio header-only at -O3 (its algorithms compiled here, not the wheel's instantiations),
# linked to the wheel's URDF parser; the definitions are those of Pinocchio's CMake config.
# Rebuilt when its source (or the paper loop it includes) is newer than the program.
pinocchio_build() {
  if [ -x "$OUT/$1" ] && [ ! "benches/compare/$1.cpp" -nt "$OUT/$1" ] \
     && [ ! benches/compare/paper_loop.hpp -nt "$OUT/$1" ]; then
    return
  fi
  g++ -O3 -DNDEBUG -std=c++17 \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
    -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
    -I"$PIN/include" -I"$PIN/include/eigen3" -I"$PIN/include/urdfdom_headers" -I"$PIN/include/urdfdom" \
    "benches/compare/$1.cpp" -o "$OUT/$1" \
    -L"$PIN/lib" -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -Wl,-rpath,"$PIN/lib"
}
