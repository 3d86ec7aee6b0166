# Checks the shader pairs in glsl/ and grades each by its problem's model on
# every push, on Mesa's lavapipe (no GPU needed), and
# publishes the grading report. `shadelab init` writes this file; shadelab's
# docs/grading.md ("CI in a students' repository") explains each step.
#
# The course sets, once, for its organisation or for the repository (Settings >
# Secrets and variables > Actions > Variables):
#   SHADELAB_GIT  the course's shadelab repository (the URL `git clone` takes)
#   SHADELAB_REV  the tag or commit to grade with; optional (default: the
#                 repository's default branch), and with it the build is cached
name: shadelab

on:
  push:
  pull_request:

# Read the repository; write the check run the JUnit publisher makes.
permissions:
  contents: read
  checks: write

jobs:
  shaders:
    runs-on: ubuntu-24.04
    # Debian 12, whose glslang and Mesa shadelab's tests and reference images
    # were made with (ubuntu-24.04's own differ).
    container: debian:bookworm
    env:
      SHADELAB_GIT: ${{ vars.SHADELAB_GIT }}
      SHADELAB_REV: ${{ vars.SHADELAB_REV }}
    steps:
      - name: Tools to fetch and build shadelab
        run: apt-get update && apt-get install -y --no-install-recommends ca-certificates curl git
      - uses: actions/checkout@v4
      # This line is what `shadelab setup --print-apt` prints.
      - name: Debian packages shadelab needs
        run: apt-get install -y --no-install-recommends build-essential glslang-dev glslang-tools spirv-tools libvulkan1 mesa-vulkan-drivers vulkan-validationlayers
      - uses: dtolnay/rust-toolchain@stable
      - name: Restore the shadelab build of SHADELAB_REV
        id: cache
        if: env.SHADELAB_REV != ''
        uses: actions/cache/restore@v4
        with:
          path: ~/.cargo/bin/shadelab
          key: shadelab-${{ vars.SHADELAB_GIT }}-${{ vars.SHADELAB_REV }}
      - name: Install shadelab
        id: install
        if: steps.cache.outputs.cache-hit != 'true'
        run: |
          if [ -z "$SHADELAB_GIT" ]; then
            echo "::error::set the Actions variable SHADELAB_GIT to the course's shadelab repository"
            exit 1
          fi
          cargo install --locked --git "$SHADELAB_GIT" ${SHADELAB_REV:+--rev "$SHADELAB_REV"} shadelab
      # Saved right after the install: a cache saved at the end of the job
      # would be lost whenever grading fails it (until every problem passes).
      - name: Save the shadelab build of SHADELAB_REV
        if: always() && env.SHADELAB_REV != '' && steps.install.outcome == 'success'
        uses: actions/cache/save@v4
        with:
          path: ~/.cargo/bin/shadelab
          key: shadelab-${{ vars.SHADELAB_GIT }}-${{ vars.SHADELAB_REV }}
      - name: Check every shader pair (naga + glslang)
        run: shadelab check
      # Graded even when a pair does not compile: the report says which.
      - name: Grade each pair by its problem's model
        if: always() && steps.install.outcome != 'failure'
        run: shadelab grade . --junit shadelab-report.xml
      - name: Publish the grading report
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: shadelab-report.xml
      - name: Keep the grading report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: shadelab-report
          path: shadelab-report.xml
