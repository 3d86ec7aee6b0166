# Checks every shader pair in glsl/ and runs the test suite on Mesa's lavapipe
# (CPU Vulkan), so no GPU is needed. It runs in a debian:bookworm container:
# every test, golden image and accuracy target here was made with Debian 12's
# glslang and Mesa, which ubuntu-24.04's own differ from. A students'
# repository has no source tree to run tools/setup or cargo in: `shadelab
# init` gives it its own workflow (docs/grading.md, "CI in a students'
# repository").
name: shaders

on:
  push:
  pull_request:

jobs:
  check:
    runs-on: ubuntu-24.04
    container: debian:bookworm
    steps:
      - name: Tools to fetch and build (the container has none)
        run: apt-get update && apt-get install -y --no-install-recommends ca-certificates curl git
      - uses: actions/checkout@v4
      - name: System packages (tools/packages.txt)
        run: tools/setup
      - uses: dtolnay/rust-toolchain@stable
      - uses: Swatinem/rust-cache@v2
      - name: Check every shader pair (naga + glslang)
        run: cargo run --release -- check glsl/
      - name: Tests (real Vulkan on lavapipe, validation layers on)
        run: cargo test
