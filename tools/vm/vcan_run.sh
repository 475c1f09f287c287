#!/usr/bin/env bash
# Run a shell script on a real vcan0: inside a small qemu VM (Debian's kernel + its CAN modules +
# a busybox initramfs), or with --native directly on a host whose kernel has vcan.
#
#   tools/vm/vcan_run.sh [--native] [--verbose] [--cache DIR] [--timeout S] [--forward PORT]... \
#                        --out OUTDIR --script GUEST.sh [FILE...]
#   tools/vm/vcan_run.sh [--cache DIR] --fetch-only
#
# The guest sees: cwd = a copy of the FILEs at the same relative paths (directories recursively),
# $OUT = a writable directory whose contents come back to OUTDIR, vcan0 up, busybox + candump/cansend
# on PATH, VCAN_RUN_MODE=vm|native. GUEST.sh runs with `sh` (busybox sh in the VM), stdin /dev/null.
# OUTDIR also gets console.log (the VM's serial console, or the script's output natively) and .rc.
# --forward PORT (repeatable): host tools reach a TCP server that GUEST.sh runs on PORT at
# 127.0.0.1:PORT of the host. In the VM: qemu user networking with a virtio-net device, restricted
# (the guest reaches nothing outside), host 127.0.0.1:PORT -> guest 10.0.2.15:PORT, the guest's
# eth0 at 10.0.2.15/24 and lo up; natively the script's server on 127.0.0.1:PORT is the host's
# already. Either way GUEST.sh gets VCAN_RUN_FORWARD="PORT ..." and VCAN_RUN_LISTEN, the address
# to listen on (0.0.0.0 in the VM, 127.0.0.1 natively). Without --forward the VM has no network.
#
# Exit status: GUEST.sh's own; 124 on timeout; 2 on bad usage, missing inputs or host tools;
# 3 with --native when the host has no vcan0 and cannot create one; 125 when the VM produced no result.
# The kernel and modules are cached under --cache (default build/vm of this repository): delete
# DIR/kernel to pick up a newer Debian kernel. See tools/vm/deps.txt for the host packages.
set -euo pipefail

prog=vcan_run
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

usage() {
  cat >&2 <<EOF
usage: tools/vm/vcan_run.sh [--native] [--verbose] [--cache DIR] [--timeout S] [--forward PORT]...
                           --out OUTDIR --script GUEST.sh [FILE...]
  Runs GUEST.sh with sh on a real vcan0 in a qemu VM (or, with --native, on this host).
  FILEs (relative paths, directories allowed) are copied to the script's cwd at the same paths;
  ELF executables among them get their shared libraries (ldd) packed too.
  \$OUT in the script is a directory whose contents come back to OUTDIR (+ console.log, .rc).
  --cache DIR   kernel/module cache (default: $repo/build/vm)
  --timeout S   whole-run limit in seconds (default 600); exit 124 when exceeded
  --native      run on this host (needs vcan0, or root to create it); exit 3 if impossible
  --forward PORT  (repeatable) make a TCP server that GUEST.sh runs on PORT reachable from this
                host at 127.0.0.1:PORT: in the VM by qemu user networking (virtio-net, restrict=on,
                guest eth0 10.0.2.15/24), natively as is. GUEST.sh gets VCAN_RUN_FORWARD="PORT ..."
                and VCAN_RUN_LISTEN (the address to listen on: 0.0.0.0 in the VM, 127.0.0.1 natively).
                Without it the VM has no network device.
  --verbose     also stream the console to stderr
  --fetch-only  only fill the kernel cache (needs the package mirror) and exit: for callers that
                then run in a network namespace without it
EOF
}
die() { echo "$prog: $*" >&2; exit 2; }         # invocation problems: usage, inputs, host tools
fail() { echo "$prog: $*" >&2; exit 125; }      # harness/VM infrastructure failures

cache=$repo/build/vm timeout_s=600 outdir='' script='' native=0 verbose=0 fetch_only=0
files=() ports=()
while [ $# -gt 0 ]; do
  case $1 in
    --cache) [ $# -ge 2 ] || { usage; exit 2; }; cache=$2; shift 2 ;;
    --timeout) [ $# -ge 2 ] || { usage; exit 2; }; timeout_s=$2; shift 2 ;;
    --out) [ $# -ge 2 ] || { usage; exit 2; }; outdir=$2; shift 2 ;;
    --script) [ $# -ge 2 ] || { usage; exit 2; }; script=$2; shift 2 ;;
    --native) native=1; shift ;;
    --fetch-only) fetch_only=1; shift ;;
    --forward) [ $# -ge 2 ] || { usage; exit 2; }; ports+=("$2"); shift 2 ;;
    --verbose|-v) verbose=1; shift ;;
    -h|--help) usage; exit 0 ;;
    --) shift; files+=("$@"); break ;;
    -*) echo "$prog: unknown option: $1" >&2; usage; exit 2 ;;
    *) files+=("$1"); shift ;;
  esac
done
if [ "$fetch_only" -eq 1 ]; then
  # nothing to run: a scratch OUTDIR and an empty script carry us to the kernel cache below
  fetch_dir=$(mktemp -d "${TMPDIR:-/tmp}/vcan_fetch.XXXXXX")
  native=0 outdir=$fetch_dir/out script=$fetch_dir/none.sh files=()
  : > "$script"
elif [ -z "$outdir" ] || [ -z "$script" ]; then usage; exit 2; fi
[[ $timeout_s =~ ^[1-9][0-9]*$ ]] || die "--timeout must be a positive number of seconds, not '$timeout_s'"
for p in ${ports[@]+"${ports[@]}"}; do
  { [[ $p =~ ^[1-9][0-9]*$ ]] && [ "$p" -le 65535 ]; } || die "--forward needs a TCP port 1..65535, not '$p'"
  [ "$(printf '%s\n' "${ports[@]}" | grep -cx "$p")" -eq 1 ] || die "--forward $p given twice"
done
{ [ -f "$script" ] && [ -r "$script" ]; } || die "guest script not found: $script"
for f in ${files[@]+"${files[@]}"}; do
  # Same relative path in the guest: absolute paths or '..' would escape the guest's cwd.
  case /$f/ in //*|*/../*) die "FILE must be a relative path without '..': $f" ;; esac
  [ -e "$f" ] || die "FILE not found: $f"
done
for t in timeout cp mktemp tar; do
  command -v "$t" >/dev/null || die "missing host tool: $t"
done

# OUTDIR: created, or emptied only when a previous run of ours marked it, so stale results never
# pass a test and a mistyped --out never wipes someone's directory.
if [ -e "$outdir" ] && [ -n "$(ls -A "$outdir" 2>/dev/null)" ]; then
  [ -e "$outdir/.vcan_run" ] || die "OUTDIR exists, is not empty and was not made by $prog: $outdir"
  find "$outdir" -mindepth 1 -delete
fi
mkdir -p "$outdir" || die "cannot create OUTDIR: $outdir"
outdir=$(cd "$outdir" && pwd)
: > "$outdir/.vcan_run"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/vcan_run.XXXXXX")
created_vcan=0
# shellcheck disable=SC2317  # called by the trap
cleanup() {
  [ "$created_vcan" -eq 0 ] || ip link del dev vcan0 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
# timeout(1) puts itself in a process group of its own, out of reach of the terminal's ^C:
# forward the signal to it (it passes it on to qemu / the script's group).
child=''
# shellcheck disable=SC2317  # called by the trap
on_signal() { [ -z "$child" ] || kill -TERM "$child" 2>/dev/null || true; exit 130; }
trap on_signal INT TERM

# run_logged CMD...: CMD with output to OUTDIR/console.log (and stderr with --verbose); sets rc.
# In the background + wait, so that a signal's trap runs at once rather than after CMD.
run_logged() {
  local tailpid=''
  "$@" </dev/null >"$outdir/console.log" 2>&1 &
  child=$!
  if [ "$verbose" -eq 1 ]; then
    tail -n +1 -s 0.1 -f --pid="$child" "$outdir/console.log" >&2 &
    tailpid=$!
  fi
  rc=0
  wait "$child" || rc=$?
  child=''
  [ -z "$tailpid" ] || wait "$tailpid" || true
}

# copy_files DEST: the FILEs at the same relative paths under DEST (symlinks followed, so the
# guest gets contents rather than links that point outside the copy).
copy_files() {
  local dest=$1 f
  for f in ${files[@]+"${files[@]}"}; do
    f=${f%/}
    if [ -d "$f" ]; then
      mkdir -p "$dest/$f" && cp -RLp "$f/." "$dest/$f/"
    else
      mkdir -p "$dest/$(dirname "$f")" && cp -Lp "$f" "$dest/$f"
    fi
  done
}

# show_tail: point at the log after a failure; console output is otherwise only in console.log.
show_tail() {
  echo "$prog: last lines of $outdir/console.log:" >&2
  tail -n 20 "$outdir/console.log" | tr -d '\r' | sed 's/^/  | /' >&2
}

# finish RC: common ending of both modes.
finish() {
  local rc=$1
  if [ "$rc" -eq 124 ]; then
    echo "$prog: guest script did not finish within its time limit (--timeout $timeout_s); partial results in $outdir" >&2
  elif [ "$rc" -ne 0 ] && [ "$verbose" -eq 0 ]; then
    show_tail
  fi
  exit "$rc"
}

############################################################################## native
if [ "$native" -eq 1 ]; then
  command -v ip >/dev/null || { echo "$prog: --native: no 'ip' command (iproute2) on this host" >&2; exit 3; }
  if ! ip link show dev vcan0 >/dev/null 2>&1; then
    # The kernel autoloads the vcan module for 'type vcan' where it exists.
    if ! err=$(ip link add dev vcan0 type vcan 2>&1); then
      echo "$prog: --native: this host has no vcan0 and cannot create one (ip: ${err//$'\n'/ })" >&2
      exit 3
    fi
    created_vcan=1
  fi
  if ! ip link set up dev vcan0 2>/dev/null && ! ip link show dev vcan0 | grep -q '[<,]UP[,>]'; then
    echo "$prog: --native: vcan0 is down and cannot be set up (need root)" >&2
    exit 3
  fi
  mkdir -p "$tmp/work" "$tmp/out"
  cp "$script" "$tmp/guest.sh"
  copy_files "$tmp/work"
  # timeout without --foreground: on expiry it kills the script's whole process group (candump too).
  # shellcheck disable=SC2317  # run by run_logged
  guest() {
    cd "$tmp/work" && OUT=$tmp/out VCAN_RUN_MODE=native VCAN_RUN_FORWARD="${ports[*]+${ports[*]}}" \
      VCAN_RUN_LISTEN=127.0.0.1 exec timeout -k 5 "$timeout_s" sh "$tmp/guest.sh"
  }
  SECONDS=0
  run_logged guest
  # busybox's timeout (should this run under it) exits 128+signal where coreutils' exits 124.
  if { [ "$rc" -eq 143 ] || [ "$rc" -eq 137 ]; } && [ "$SECONDS" -ge "$timeout_s" ]; then rc=124; fi
  cp -Rp "$tmp/out/." "$outdir/"
  echo "$rc" > "$outdir/.rc"
  finish "$rc"
fi

############################################################################## VM
for t in qemu-system-x86_64 cpio gzip ldd busybox candump cansend apt-get apt-cache dpkg flock truncate; do
  command -v "$t" >/dev/null || die "missing host tool: $t (see tools/vm/deps.txt)"
done
busybox_bin=$(command -v busybox)
if ldd "$busybox_bin" >/dev/null 2>&1; then
  die "$busybox_bin is dynamically linked: install busybox-static"
fi

# Modules in insmod order (dependencies first; modinfo's depends= lines, Debian 6.1): virtio
# and virtio_blk carry the results disk, the rest is the CAN stack. All are =m in Debian's config.
modules=(virtio_ring virtio virtio_pci_legacy_dev virtio_pci_modern_dev virtio_pci virtio_blk
         can can-raw can-dev vcan)
# --forward only: the network device (virtio_net needs net_failover, which needs failover). They
# are always fetched with the rest, but checked for and loaded only with --forward, so a cache
# from before this option still serves runs without it.
net_modules=(failover net_failover virtio_net)
all_modules=("${modules[@]}" "${net_modules[@]}")
if [ "${#ports[@]}" -gt 0 ]; then
  # after virtio_blk (virtio core loaded), before the CAN stack
  modules=(virtio_ring virtio virtio_pci_legacy_dev virtio_pci_modern_dev virtio_pci virtio_blk
           "${net_modules[@]}" can can-raw can-dev vcan)
fi

kdir=$cache/kernel
kernel_ok() {
  local m
  [ -s "$kdir/vmlinuz" ] || return 1
  for m in "${modules[@]}"; do [ -s "$kdir/$m.ko" ] || return 1; done
}

# fetch_kernel: Debian's current 6.1 kernel package -> $kdir/{vmlinuz,*.ko,PACKAGE}. Nothing is
# installed on the host: the .deb is only unpacked in a scratch directory.
fetch_kernel() {
  local pkg dl x mdir m src found
  resolve() { { apt-cache depends linux-image-amd64 2>/dev/null || true; } |
                sed -n 's/^ *Depends: \(linux-image-6\.1\.0-[0-9]*-amd64\)$/\1/p' | head -n 1; }
  # apt drops to user _apt for downloads; our scratch dir is not its to write: say so explicitly.
  download() { (cd "$dl" && apt-get download -q -o APT::Sandbox::User="$(id -un)" "$pkg" >/dev/null); }
  update() {
    [ "$(id -u)" -eq 0 ] || fail "$1: run 'apt-get update' as root"
    echo "$prog: $1: running apt-get update" >&2
    apt-get update -qq >&2 || fail "apt-get update failed"
  }
  pkg=$(resolve)
  # A fresh machine may have no package lists yet; old lists may name a kernel the mirror dropped.
  if [ -z "$pkg" ]; then
    update "apt-cache knows no linux-image-amd64"
    pkg=$(resolve)
    [ -n "$pkg" ] || fail "cannot resolve linux-image-amd64 to a linux-image-6.1.0-*-amd64 package"
  fi
  echo "$prog: fetching $pkg into $kdir (once)" >&2
  rm -rf "$cache"/dl.*        # left by an interrupted fetch (we hold the lock)
  dl=$(mktemp -d "$cache/dl.XXXXXX")
  if ! download; then
    update "apt-get download $pkg failed"
    pkg=$(resolve)
    download || { rm -rf "$dl"; fail "apt-get download ${pkg:-linux-image-6.1.0-*-amd64} failed"; }
  fi
  x=$dl/x
  dpkg -x "$dl"/"$pkg"_*.deb "$x" || { rm -rf "$dl"; fail "dpkg -x of $pkg failed"; }
  mkdir -p "$dl/kernel"
  found=("$x"/boot/vmlinuz-*)
  cp "${found[0]}" "$dl/kernel/vmlinuz" 2>/dev/null || { rm -rf "$dl"; fail "no boot/vmlinuz-* in $pkg"; }
  found=("$x"/boot/config-*)
  cp "${found[0]}" "$dl/kernel/config" 2>/dev/null || true   # only to check CONFIG_PVH
  found=("$x"/lib/modules/* "$x"/usr/lib/modules/*)          # usr/ should the package move there
  for mdir in "${found[@]}" ''; do [ -d "$mdir/kernel" ] && break; done
  [ -n "$mdir" ] || { rm -rf "$dl"; fail "no lib/modules/*/kernel in $pkg"; }
  for m in "${all_modules[@]}"; do
    src=$(find "$mdir/kernel" -name "$m.ko" -o -name "$m.ko.xz" -o -name "$m.ko.zst" -o -name "$m.ko.gz" |
          head -n 1)
    [ -n "$src" ] || { rm -rf "$dl"; fail "module $m not found in $pkg"; }
    # Decompress on the host: busybox insmod and the kernel need not understand compressed .ko.
    case $src in
      *.ko) cp "$src" "$dl/kernel/$m.ko" ;;
      *.xz) xz -dc "$src" > "$dl/kernel/$m.ko" ;;
      *.zst) zstd -qdc "$src" > "$dl/kernel/$m.ko" ;;
      *.gz) gzip -dc "$src" > "$dl/kernel/$m.ko" ;;
    esac || { rm -rf "$dl"; fail "cannot decompress $src"; }
  done
  echo "$pkg $(basename "$mdir")" > "$dl/kernel/PACKAGE"
  rm -rf "$kdir"
  mv "$dl/kernel" "$kdir"
  rm -rf "$dl"
}

# extract_vmlinux: the uncompressed ELF inside vmlinuz. qemu boots it through its PVH entry
# (CONFIG_PVH=y in Debian), skipping the xz decompression that costs ~3 s per boot under TCG.
# Where that is impossible, mark it and boot vmlinuz as is.
extract_vmlinux() {
  local off magic   # (process substitution, not a pipe: xz stops early and tail's SIGPIPE would fail it)
  off=$(LC_ALL=C grep -abo $'\xfd7zXZ' "$kdir/vmlinuz" | head -n 1 | cut -d: -f1 || true)
  if [ -n "$off" ] && grep -q '^CONFIG_PVH=y' "$kdir/config" 2>/dev/null && command -v xz >/dev/null &&
     xz -dc --single-stream < <(tail -c +"$((off + 1))" "$kdir/vmlinuz") > "$kdir/vmlinux.tmp" 2>/dev/null; then
    LC_ALL=C IFS= read -r -n 4 -d '' magic < "$kdir/vmlinux.tmp" || true
    if [ "$magic" = $'\x7fELF' ]; then mv "$kdir/vmlinux.tmp" "$kdir/vmlinux"; return; fi
  fi
  rm -f "$kdir/vmlinux.tmp"
  : > "$kdir/no-vmlinux"
}

mkdir -p "$cache" || die "cannot create cache dir: $cache"
cache=$(cd "$cache" && pwd) kdir=$cache/kernel
# flock: two harness runs (e.g. parallel make) must not fetch into the same cache at once.
exec 9>"$cache/.lock"
flock 9
kernel_ok || fetch_kernel
kernel_ok || fail "kernel cache incomplete after fetch: $kdir"
[ -e "$kdir/vmlinux" ] || [ -e "$kdir/no-vmlinux" ] || extract_vmlinux
flock -u 9
exec 9>&-
if [ "$fetch_only" -eq 1 ]; then rm -rf "$fetch_dir"; echo "$prog: kernel cache ready: $kdir" >&2; exit 0; fi

# ---------------------------------------------------------------- initramfs
root=$tmp/root
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,dev,proc,sys,tmp,out,work,harness/modules}
cp "$busybox_bin" "$root/bin/busybox"
# Applet symlinks on the host: the guest can then run its /init as '#!/bin/sh' directly.
for a in $("$busybox_bin" --list-full); do
  [ -e "$root/$a" ] || ln -s /bin/busybox "$root/$a"
done
for m in "${modules[@]}"; do cp "$kdir/$m.ko" "$root/harness/modules/"; done
printf '%s\n' "${modules[@]}" > "$root/harness/modules.order"
cp "$script" "$root/harness/guest.sh"
copy_files "$root/work"
# Extra guest tools (busybox has no CAN applets).
cp -L "$(command -v candump)" "$(command -v cansend)" "$root/usr/bin/"

# pack_libs ELF: copy the shared libraries and loader that ldd reports, at the same paths.
# (Libraries a program dlopen()s at run time are invisible to ldd: pass those as FILEs.)
libdirs=
pack_libs() {
  local elf=$1 out line lib
  out=$(ldd "$elf" 2>&1) || return 0       # static, or not for this machine: nothing to pack
  case $out in *"not a dynamic executable"*|*"statically linked"*) return 0 ;; esac
  while IFS= read -r line; do
    case $line in
      *"=> not found"*) die "${elf#"$root"/}: ldd cannot find ${line%% =>*}" ;;
      *"=> /"*) lib=${line#*=> }; lib=${lib%% (*} ;;
      [[:space:]]/*) lib=${line#"${line%%[![:space:]]*}"}; lib=${lib%% (*} ;;
      *) continue ;;                       # linux-vdso and the like live in the kernel
    esac
    if [ ! -e "$root$lib" ]; then
      mkdir -p "$root$(dirname "$lib")"
      cp -L "$lib" "$root$lib"
      case ":$libdirs:" in *":$(dirname "$lib"):"*) ;; *) libdirs=$libdirs:$(dirname "$lib") ;; esac
    fi
  done <<<"$out"
}
is_elf() { local magic; LC_ALL=C IFS= read -r -n 4 -d '' magic < "$1" || true; [ "$magic" = $'\x7fELF' ]; }
while IFS= read -r -d '' f; do
  is_elf "$f" && pack_libs "$f"
done < <(find "$root/work" "$root/usr/bin/candump" "$root/usr/bin/cansend" -type f \
           \( -perm /111 -o -name '*.so' -o -name '*.so.*' \) -print0)

# Guest-side limit a little below the host's, so a hung script is killed in the guest and its
# partial $OUT still comes back; the host-side timeout is the hard stop.
if [ "$timeout_s" -gt 60 ]; then guest_t=$((timeout_s - 30)); else guest_t=$((timeout_s * 2 / 3 + 1)); fi

# --forward: qemu user networking, restricted (no way out for the guest; the host forwards work)
netdev='' fwd=0
if [ "${#ports[@]}" -gt 0 ]; then
  fwd=1
  netdev=user,id=net0,restrict=on
  for p in "${ports[@]}"; do netdev=$netdev,hostfwd=tcp:127.0.0.1:$p-:$p; done
fi

cat > "$root/init" <<EOF
#!/bin/sh
# /init of $prog: mount, load modules, bring up vcan0, run /harness/guest.sh, hand back \$OUT.
export PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin HOME=/tmp TMPDIR=/tmp
export LD_LIBRARY_PATH=${libdirs#:}
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mount -t tmpfs -o mode=1777 tmpfs /tmp
mount -t tmpfs -o mode=0755 tmpfs /out
exec </dev/null >/dev/console 2>&1
bail() { echo "$prog-guest: \$*"; echo "VCAN_RUN_RC=125"; sync; poweroff -f; }
for m in \$(cat /harness/modules.order); do
  insmod /harness/modules/\$m.ko || bail "insmod \$m failed"
done
ip link add dev vcan0 type vcan && ip link set up dev vcan0 || bail "cannot bring up vcan0"
if [ $fwd -eq 1 ]; then
  # virtio_net probes asynchronously too; the address is qemu user networking's default guest one
  i=0; while [ ! -e /sys/class/net/eth0 ] && [ \$i -lt 50 ]; do sleep 0.1; i=\$((i + 1)); done
  ip link set up dev lo && ip addr add 10.0.2.15/24 dev eth0 && ip link set up dev eth0 ||
    bail "cannot bring up eth0 (10.0.2.15/24) for --forward"
fi
# virtio_blk probes asynchronously: wait for the results disk.
i=0; while [ ! -b /dev/vda ] && [ \$i -lt 50 ]; do sleep 0.1; i=\$((i + 1)); done
[ -b /dev/vda ] || bail "no results disk /dev/vda"
echo "VCAN_RUN_BOOTED uptime=\$(cut -d' ' -f1 /proc/uptime)"
cd /work
# Own watchdog rather than busybox timeout, which exits 143, not 124; setsid so that the kill
# reaches the script's children (a background candump) too.
OUT=/out VCAN_RUN_MODE=vm VCAN_RUN_FORWARD="${ports[*]+${ports[*]}}" VCAN_RUN_LISTEN=0.0.0.0 setsid sh /harness/guest.sh &
gpid=\$!
( sleep $guest_t; : > /harness/timed-out; kill -TERM -\$gpid; sleep 5; kill -KILL -\$gpid ) 2>/dev/null &
wpid=\$!
wait \$gpid
rc=\$?
kill \$wpid 2>/dev/null
[ -e /harness/timed-out ] && { echo "$prog-guest: script killed after $guest_t s"; rc=124; }
echo "\$rc" > /out/.rc
echo "VCAN_RUN_RC=\$rc uptime=\$(cut -d' ' -f1 /proc/uptime)"
# The results go back as a raw tar stream on the second disk: no filesystem module needed.
tar cf /dev/vda -C /out . || echo "$prog-guest: writing results to /dev/vda failed"
sync
poweroff -f
EOF
chmod 755 "$root/init" "$root/harness/guest.sh"

img=$tmp/initrd.img
# -R 0:0: files belong to root in the guest whoever builds the image. gzip -1: with 27 MB debug
# binaries it saves ~1 s of host time over -6, and the guest unpacks it as fast.
(cd "$root" && find . -print0 | cpio -o -0 -H newc -R 0:0 --quiet) | gzip -1 > "$img"

# ---------------------------------------------------------------- run
disk=$tmp/results.img
truncate -s 256M "$disk"          # sparse; bounded anyway by the guest's 512 MiB of RAM
kernel=$kdir/vmlinuz
[ -e "$kdir/vmlinux" ] && kernel=$kdir/vmlinux
qemu=(qemu-system-x86_64 -accel tcg -smp 1 -m 512 -nographic -no-reboot
      -kernel "$kernel" -initrd "$img" -append "console=ttyS0 panic=-1 quiet"
      -drive "file=$disk,format=raw,if=virtio")
if [ -n "$netdev" ]; then
  # romfile= : no PXE option ROM (the kernel is booted directly; Debian ships the ROM apart)
  qemu+=(-netdev "$netdev" -device virtio-net-pci,netdev=net0,romfile=)
else
  qemu+=(-nic none)
fi
t0=$(date +%s.%N)
run_logged timeout -k 5 "$timeout_s" "${qemu[@]}"
qrc=$rc
t1=$(date +%s.%N)
if [ "$qrc" -eq 124 ] || [ "$qrc" -eq 137 ]; then
  echo "$prog: VM did not finish within $timeout_s s: killed qemu (see $outdir/console.log)" >&2
  exit 124
fi
[ "$qrc" -eq 0 ] || { show_tail; fail "qemu failed with status $qrc"; }

tar -xf "$disk" -C "$outdir" --no-same-owner 2>/dev/null || true
rc=$(cat "$outdir/.rc" 2>/dev/null || true)
if ! [[ $rc =~ ^[0-9]+$ ]]; then
  # Results disk unreadable: fall back on the status line of the console.
  rc=$(tr -d '\r' < "$outdir/console.log" | sed -n 's/^VCAN_RUN_RC=\([0-9]*\).*/\1/p' | tail -n 1)
  [ -n "$rc" ] || { show_tail; fail "the VM ended without a result"; }
  echo "$prog: results disk unreadable; status taken from the console" >&2
  echo "$rc" > "$outdir/.rc"
fi
# Marker of ours (lets the next run empty OUTDIR) with the numbers worth knowing.
awk -v a="$t0" -v b="$t1" -v s="$(stat -c %s "$img")" -v k="$(cat "$kdir/PACKAGE")" \
  -v f="$(basename "$kernel")" \
  'BEGIN { printf "kernel %s (%s)\ninitrd %d bytes\nqemu %.1f s\n", k, f, s, b - a }' > "$outdir/.vcan_run"
finish "$rc"
