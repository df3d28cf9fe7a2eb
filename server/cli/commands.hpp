// The sub-commands of `arabesque` (server/README.md). Each returns the process exit code:
// 0 success, 1 errors in the input, 2 usage. stdout carries only the output.
#pragma once

namespace server::cli {

int check(int argc, char** argv);  // arabesque check FILE...
int pose(int argc, char** argv);   // arabesque pose FILE [--fps N] [--effort ...] [--turnout DEG]
// arabesque export FILE --format glb|bvh -o OUT [--fps N] [--effort ...] [--turnout DEG] ...
int export_motion(int argc, char** argv);
int avatar(int argc, char** argv);  // arabesque avatar -o OUT

}  // namespace server::cli
