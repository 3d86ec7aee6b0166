# pre-commit (https://pre-commit.com) runs `shadelab check` on the shader files
# a commit touches and refuses the commit when one has an error. Once, in this
# folder: `sudo apt install pre-commit` (or `pipx install pre-commit`), then
# `pre-commit install`. It runs the shadelab
# you installed (`cargo install`, as the course says). To have pre-commit build
# shadelab itself instead, name the course's shadelab repository and its hook:
#
#   repos:
#     - repo: <the course's shadelab repository>
#       rev: <a tag or commit>
#       hooks:
#         - id: shadelab-check
repos:
  - repo: local
    hooks:
      - id: shadelab-check
        name: shadelab check
        entry: shadelab check
        language: system
        files: '(?i)(^|/)(vs|fs)[^/]*\.txt$|\.(vert|frag)$'
        pass_filenames: true
