#!/usr/bin/env bash
# The Debian package: `cpack` in the build directory makes pantilt_<version>_<arch>.deb; its
# control fields and contents are what a Debian user needs (the tools in /usr/bin, the
# libraries, headers, CMake and pkg-config files, the Python module and its stub where Debian's
# python3 finds them, the firmware, the docs and rig templates); apt resolves it. Then, when the
# test may install packages (root, or sudo without a password) and pantilt is not installed
# already: apt installs it, the tools are on the PATH and run, Debian's python3 imports the
# module from /usr, the README's example builds with `pkg-config pantilt-io`, pt_fwsim finds the
# installed firmware; apt removes it and not one of its files is left.
#   package_deb.sh BUILD_DIR WORK_DIR SOURCE_DIR FIRMWARE(ON|OFF)
set -euo pipefail
build=$1 work=$2 source=$3 firmware=$4
rm -rf "$work"
mkdir -p "$work"
fail() { echo "package_deb: $*" >&2; exit 1; }

echo "== cpack"
cpack --config "$build/CPackConfig.cmake" -B "$work" >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack failed"; }
debs=("$work"/pantilt_*.deb)
[ "${#debs[@]}" -eq 1 ] && [ -f "${debs[0]}" ] || fail "cpack made no single pantilt_*.deb: ${debs[*]}"
deb=${debs[0]}
rm -rf "$work/_CPack_Packages"

echo "== control: $(basename "$deb")"
control=$(dpkg-deb -f "$deb")
echo "$control" | grep -q "^Package: pantilt$" || fail "no 'Package: pantilt' in: $control"
depends=$(dpkg-deb -f "$deb" Depends)
for needed in python3-numpy libopencv-core libyaml-cpp libserial libstdc++6; do
  [[ $depends == *"$needed"* ]] || fail "Depends lacks $needed: $depends"
done

echo "== contents"
dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|' >"$work/contents.txt"
expected=(/usr/bin/pt_calibrate /usr/bin/pt_aim /usr/bin/pt_sim /usr/bin/pt_eval /usr/bin/pt_check /usr/bin/pt_track /usr/bin/pt_view
  /usr/include/pantilt/core.hpp /usr/include/pantilt/io/calibration_file.hpp /usr/lib/libpantilt_core.a
  /usr/lib/cmake/pantilt/pantiltConfig.cmake /usr/lib/pkgconfig/pantilt-io.pc /usr/lib/pkgconfig/pantilt-core.pc
  /usr/share/doc/pantilt/README.md /usr/share/doc/pantilt/docs/python.md
  /usr/share/pantilt/rigs/webcam-640x480-sg90.yaml)
python_dir=$(/usr/bin/python3 -c 'import sys; print(f"/usr/lib/python{sys.version_info[0]}.{sys.version_info[1]}/dist-packages")')
expected+=("$python_dir/pantilt-stubs/__init__.pyi")
if [ "$firmware" = ON ]; then expected+=(/usr/bin/pt_fwsim /usr/share/pantilt/firmware/pantilt.elf /usr/share/pantilt/firmware/pantilt.hex); fi
for path in "${expected[@]}"; do
  grep -qx "$path" "$work/contents.txt" || fail "the package lacks $path"
done
grep -q "^$python_dir/pantilt\.cpython-.*\.so$" "$work/contents.txt" || fail "the package lacks the Python module in $python_dir"
if grep -v -E '^/$|^/usr/?$|^/usr/(bin|include|lib|share)(/|$)' "$work/contents.txt"; then fail "files outside /usr/{bin,include,lib,share}"; fi

echo "== apt resolves it"
apt-get install --simulate --no-install-recommends "$deb" >"$work/simulate.log" 2>&1 || { cat "$work/simulate.log"; fail "apt-get --simulate failed"; }
grep -q "^Inst pantilt " "$work/simulate.log" || { cat "$work/simulate.log"; fail "apt-get --simulate would not install pantilt"; }

sudo=()
if ((EUID != 0)); then
  if ! sudo -n true 2>/dev/null; then
    echo "package_deb: not root and no password-less sudo: the installation itself is not tried"
    exit 0
  fi
  sudo=(sudo -n)
fi
if dpkg-query -W -f='${Status}' pantilt 2>/dev/null | grep -q "install ok installed"; then
  echo "package_deb: a pantilt package is installed on this machine already: left alone, the installation is not tried"
  exit 0
fi

installed=0
cleanup() { if ((installed)); then "${sudo[@]}" apt-get remove -y -q pantilt >/dev/null 2>&1 || true; fi; }
trap cleanup EXIT
echo "== apt install"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get install -y -q --no-install-recommends "$deb" >"$work/install.log" 2>&1 || { cat "$work/install.log"; fail "apt-get install failed"; }
installed=1
dpkg -L pantilt >"$work/installed.txt"
for tool in pt_calibrate pt_aim pt_sim pt_eval pt_check pt_track pt_view; do
  [ "$(PATH=/usr/local/bin:/usr/bin:/bin type -P "$tool")" = "/usr/bin/$tool" ] || fail "$tool is not on the PATH"
  env PATH=/usr/bin:/bin "$tool" --help >"$work/help.txt" || fail "$tool --help failed"
  grep -q "Usage" "$work/help.txt" || fail "$tool --help printed no usage"
done
module=$(cd / && env -u PYTHONPATH /usr/bin/python3 -c "import pantilt; print(pantilt.__file__); print(pantilt.aim(pantilt.paper_model(), [0.4, -0.3, 2.0]).status)")
[[ $module == "$python_dir/pantilt."*$'\n'ok ]] || fail "import pantilt from /usr: $module"
g++ -std=c++17 -o "$work/aim_from_file" "$source/examples/cpp/aim_from_file.cpp" $(pkg-config --cflags --libs pantilt-io) \
  || fail "the README's example does not build with pkg-config pantilt-io"
"$work/aim_from_file" "$source/examples/paper-rig.yaml" 0.4 -0.3 2.0 | grep -q "^pan " || fail "the example built against the package does not aim"
if [ "$firmware" = ON ]; then
  env PATH=/usr/bin:/bin pt_fwsim --link "$work/board" --seconds 0.1 --quiet >/dev/null || fail "pt_fwsim does not find the installed firmware"
fi

echo "== apt remove"
"${sudo[@]}" apt-get remove -y -q pantilt >"$work/remove.log" 2>&1 || { cat "$work/remove.log"; fail "apt-get remove failed"; }
installed=0
while read -r path; do
  if [ -f "$path" ] || { [ -d "$path" ] && [[ $path == */pantilt* ]]; }; then fail "apt remove left $path"; fi
done <"$work/installed.txt"
echo "package_deb: installed, used and removed cleanly"
