#!/usr/bin/env bash
# Gradescope runs this once, when it builds the course's autograder image
# (Ubuntu or Debian): the packages shadelab needs, as the binary itself lists
# them (`shadelab setup --print-apt`), lavapipe among them: Gradescope's
# machines have no GPU.
set -euo pipefail
src=/autograder/source
chmod +x "$src/shadelab" "$src/run_autograder"
apt-get update
eval "$("$src/shadelab" setup --print-apt)"
cp "$src/run_autograder" /autograder/run_autograder
