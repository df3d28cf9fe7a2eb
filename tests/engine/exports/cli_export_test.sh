#!/usr/bin/env bash
# The `arabesque export` and `arabesque avatar` commands end to end: exit codes (0 written,
# 1 score or write errors, 2 usage), file:line:col diagnostics on stderr, files written only on
# success and nothing on stdout. Usage: cli_export_test.sh ARABESQUE REPO_ROOT WORK_DIR
set -u
ARABESQUE=$1
ROOT=$2
WORK=$3
rm -rf "$WORK" && mkdir -p "$WORK"
DATA="$ROOT/tests/engine/exports/data"
fails=0

# expect CODE DESCRIPTION -- COMMAND...: runs it with stdout/stderr captured in $WORK/out, err.
expect() {
  local want=$1 what=$2
  shift 3
  "$@" >"$WORK/out" 2>"$WORK/err"
  local got=$?
  if [ "$got" != "$want" ]; then
    echo "FAIL: $what: exit $got, expected $want"
    sed 's/^/  stderr: /' "$WORK/err" | head -5
    fails=$((fails + 1))
  fi
}
check() {  # check DESCRIPTION CONDITION...
  local what=$1
  shift
  if ! "$@"; then
    echo "FAIL: $what"
    fails=$((fails + 1))
  fi
}
magic() { [ "$(head -c 4 "$1")" = "glTF" ]; }

# --help
expect 0 "export --help" -- "$ARABESQUE" export --help
check "export --help prints the usage on stdout" grep -q "usage: arabesque export" "$WORK/out"
expect 0 "avatar --help" -- "$ARABESQUE" avatar --help
check "avatar --help prints the usage" grep -q "usage: arabesque avatar" "$WORK/out"

# usage errors: 2, a message, nothing written
expect 2 "export without arguments" -- "$ARABESQUE" export
check "usage error explains itself" grep -q "arabesque export:" "$WORK/err"
expect 2 "export without -o" -- "$ARABESQUE" export "$DATA/solo.bmn" --format glb
expect 2 "unknown format" -- "$ARABESQUE" export "$DATA/solo.bmn" --format fbx -o "$WORK/x.fbx"
expect 2 "format not given nor implied" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.dat"
expect 2 "fps out of range" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.glb" --fps 0
expect 2 "fps not a number" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.glb" --fps fast
expect 2 "bad effort" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.glb" --effort heavy
expect 2 "effort out of range" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.glb" --effort weight=2
expect 2 "turnout out of range" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.glb" --turnout 120
expect 2 "unknown option" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.glb" --speed 2
expect 2 "units with glb" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/x.glb" --units cm
expect 2 "unknown dancer" -- "$ARABESQUE" export "$DATA/duet.bmn" -o "$WORK/x.glb" --dancer Z
check "unknown dancer lists the dancers" grep -q "A, D" "$WORK/err"
expect 2 "two score files" -- "$ARABESQUE" export "$DATA/solo.bmn" "$DATA/duet.bmn" -o "$WORK/x.glb"
expect 2 "avatar without -o" -- "$ARABESQUE" avatar
expect 2 "avatar with a stray argument" -- "$ARABESQUE" avatar extra -o "$WORK/a.glb"
check "nothing was written by usage errors" [ ! -e "$WORK/x.glb" ] && [ ! -e "$WORK/a.glb" ]

# score errors: 1 with file:line:col: error:
printf 'bmn 1\nbar 1\nframe at 1\n  right-foot 1 0 level suport\n' >"$WORK/bad.bmn"
expect 1 "a score with a syntax error" -- "$ARABESQUE" export "$WORK/bad.bmn" -o "$WORK/bad.glb"
check "syntax error as file:line:col" grep -Eq "^$WORK/bad.bmn:4:[0-9]+: error: " "$WORK/err"
check "no file for a bad score" [ ! -e "$WORK/bad.glb" ]
printf 'bmn 1\nbar 1\nframe at 1\n  right-hand 1 0 front\n' >"$WORK/unreachable.bmn"
expect 1 "a score the rules reject" -- "$ARABESQUE" export "$WORK/unreachable.bmn" -o "$WORK/u.bvh"
check "rule error as file:line:col" grep -Eq "^$WORK/unreachable.bmn:4:[0-9]+: error: " "$WORK/err"
expect 1 "a missing score" -- "$ARABESQUE" export "$WORK/none.bmn" -o "$WORK/none.glb"
check "missing score named" grep -q "none.bmn:1:1: error: cannot read" "$WORK/err"

# write errors: 1, a clear message, no temporary file left
expect 1 "a folder that does not exist" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/no/such/dir/x.glb"
check "missing folder explained" grep -q "does not exist" "$WORK/err"
mkdir -p "$WORK/adir"
expect 1 "a folder as the output" -- "$ARABESQUE" export "$DATA/solo.bmn" --format glb -o "$WORK/adir"
check "folder output explained" grep -q "is a folder" "$WORK/err"
if [ "$(id -u)" != 0 ]; then
  mkdir -p "$WORK/ro" && chmod 555 "$WORK/ro"
  expect 1 "a read-only folder" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/ro/x.glb"
  check "permission explained" grep -qi "permission" "$WORK/err"
  chmod 755 "$WORK/ro"
fi

# success: 0, the file, nothing on stdout
expect 0 "export glb" -- "$ARABESQUE" export "$DATA/duet.bmn" --format glb -o "$WORK/duet.glb"
check "glb written" magic "$WORK/duet.glb"
check "stdout is empty" [ ! -s "$WORK/out" ]
expect 0 "export glb, format from the extension, options" -- "$ARABESQUE" export "$DATA/solo.bmn" \
  -o "$WORK/solo.glb" --fps 24 --effort weight=0.5,time=-1 --turnout 60
check "glb written (2)" magic "$WORK/solo.glb"
expect 0 "export bvh" -- "$ARABESQUE" export "$DATA/duet.bmn" --format bvh -o "$WORK/duet.bvh" --dancer D --units cm
check "bvh written" grep -q "^HIERARCHY" "$WORK/duet.bvh"
check "bvh in centimetres" grep -q "OFFSET 0.000000 10.000000 -1.000000" "$WORK/duet.bvh"
check "bvh root offset is zero" grep -qzP "ROOT hips\n\\{\n\tOFFSET 0.000000 0.000000 0.000000\n" "$WORK/duet.bvh"
expect 0 "export bvh of a duet without --dancer" -- "$ARABESQUE" export "$DATA/duet.bmn" -o "$WORK/a.bvh"
check "notes which dancer was written" grep -q 'writing "A"' "$WORK/err"
expect 0 "export to stdout" -- "$ARABESQUE" export "$DATA/solo.bmn" --format glb -o -
check "glb on stdout" magic "$WORK/out"
echo old >"$WORK/replace.glb"
expect 0 "export over an existing file" -- "$ARABESQUE" export "$DATA/solo.bmn" -o "$WORK/replace.glb"
check "existing file replaced" magic "$WORK/replace.glb"
expect 0 "avatar" -- "$ARABESQUE" avatar -o "$WORK/dancer.glb"
check "avatar written" magic "$WORK/dancer.glb"
check "no temporary files left" [ -z "$(find "$WORK" -name '.*.tmp-*')" ]

# --avatar (issue 16): your own avatar, a test rig written by write_odd_rig
if [ -n "${ODD_RIG:-}" ]; then
  "$ODD_RIG" unreal "$WORK/unreal.gltf" && "$ODD_RIG" octopus "$WORK/octopus.gltf"
  expect 0 "export --avatar" -- "$ARABESQUE" export "$DATA/duet.bmn" --avatar "$WORK/unreal.gltf" -o "$WORK/own.glb"
  check "own-avatar glb written" magic "$WORK/own.glb"
  check "own-avatar glb of a duet names each dancer's bones" grep -q "lowerarm_l_D" "$WORK/own.glb"
  check "own-avatar glb of a duet has a root per dancer" grep -q '"dancer D"' "$WORK/own.glb"
  expect 0 "export --avatar --dancer" -- "$ARABESQUE" export "$DATA/duet.bmn" --avatar "$WORK/unreal.gltf" --dancer D -o "$WORK/own-b.glb"
  check "own-avatar glb of one dancer keeps the rig's names" grep -q '"lowerarm_l"' "$WORK/own-b.glb"
  expect 0 "pose --avatar" -- "$ARABESQUE" pose "$DATA/solo.bmn" --avatar "$WORK/unreal.gltf"
  check "pose --avatar prints poses" grep -q '"arabesque.pose/1"' "$WORK/out"
  expect 0 "export --avatar bvh" -- "$ARABESQUE" export "$DATA/solo.bmn" --avatar "$WORK/unreal.gltf" -o "$WORK/own.bvh"
  check "own-avatar bvh written" grep -q "^HIERARCHY" "$WORK/own.bvh"
  expect 1 "export --avatar not a humanoid" -- "$ARABESQUE" export "$DATA/solo.bmn" --avatar "$WORK/octopus.gltf" -o "$WORK/octo.glb"
  check "the error names the missing bones" grep -q "octopus.gltf: not a humanoid: no bone for hips, spine, head, leftUpperArm" "$WORK/err"
  check "nothing written for a refused avatar" [ ! -e "$WORK/octo.glb" ]
  expect 1 "pose --avatar not a humanoid" -- "$ARABESQUE" pose "$DATA/solo.bmn" --avatar "$WORK/octopus.gltf"
  check "pose names the missing bones" grep -q "not a humanoid: no bone for hips" "$WORK/err"
  check "pose prints nothing for a refused avatar" [ ! -s "$WORK/out" ]
  expect 1 "export --avatar missing file" -- "$ARABESQUE" export "$DATA/solo.bmn" --avatar "$WORK/none.glb" -o "$WORK/none-out.glb"
  check "missing avatar named" grep -q "none.glb: cannot open the file" "$WORK/err"
else
  echo "ODD_RIG not set: --avatar checks skipped"
fi

if [ "$fails" != 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "all export command checks passed"
