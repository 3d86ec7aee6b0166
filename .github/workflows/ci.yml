# Checks every shader pair in glsl/ and runs the test suite on Mesa's lavapipe
# (CPU Vulkan), so no GPU is needed. A course can copy this file into the
# repository where students hand in their shaders.
name: shaders

on:
  push:
  pull_request:

jobs:
  check:
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v4
      - name: System packages (glslang, SPIR-V tools, Vulkan loader, lavapipe, validation layers)
        run: sudo tools/setup
      - uses: dtolnay/rust-toolchain@stable
      - uses: Swatinem/rust-cache@v2
      - name: Check every shader pair (naga + glslang)
        run: cargo run --release -- check glsl/
      - name: Tests (real Vulkan on lavapipe, validation layers on)
        run: cargo test
