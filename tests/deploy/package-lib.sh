# Shell helpers of the package tests (sourced; test_package_*.sh).
# pkg_build BUILD_DIR OUT_DIR [RELEASE]: the Debian packages of BUILD_DIR's
# install rules (as tools/package makes them, without its Release build) in
# OUT_DIR, of Debian revision RELEASE if given.
pkg_build() {
  local rel=()
  [ -z "${3:-}" ] || rel=(-D CPACK_DEBIAN_PACKAGE_RELEASE="$3")
  mkdir -p "$2"
  cpack --config "$1/CPackConfig.cmake" "${rel[@]}" -B "$2" >"$2/cpack.log" 2>&1 ||
    { cat "$2/cpack.log" >&2; echo "FAIL: cpack" >&2; exit 1; }
  rm -rf "$2/_CPack_Packages"
}
# The packages tools/package makes, one per component of deploy/Packaging.cmake.
pkg_names=(flight-pipeline-common flight-pipeline-predictor flight-pipeline-safety-monitor
           flight-pipeline-route-planner flight-pipeline-tools flight-pipeline-display)
# pkg_bad NAME: true for a development package or a compiler (and what
# only a build needs): -dev, -dbg, gcc, g++, cpp, clang, llvm, binutils,
# make, cmake, pkg-config, build-essential, dpkg-dev, gfortran
pkg_bad() {
  [[ $1 =~ -dev$|-dbg$ ]] ||
  [[ $1 =~ ^(gcc|g\+\+|cpp|clang|llvm|binutils|make|cmake|pkg-config|pkgconf|build-essential|dpkg-dev|gfortran|mpi-default-bin)(-[0-9.]+)?$ ]] ||
  [[ $1 =~ ^(gcc|g\+\+|cpp|clang|llvm)-[0-9]+(-.*)?$ && ! $1 =~ -base$ ]] ||
  [[ $1 =~ ^binutils(-.*)?$|^cmake-data$ ]]
}
