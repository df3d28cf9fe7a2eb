// The sub-commands of `arabesque` (interfaces.md). Each returns the process exit code:
// 0 success, 1 errors in the input, 2 usage. stdout carries only the output.
#pragma once

namespace server::cli {

int check(int argc, char** argv);  // arabesque check FILE...
int pose(int argc, char** argv);   // arabesque pose FILE [--fps N] [--effort ...] [--turnout DEG]

}  // namespace server::cli
