# A hook for the pre-commit framework (https://pre-commit.com): checks the shader
# files a commit touches with `shadelab check`. In a project that uses it:
#
#   repos:
#     - repo: <this repository>
#       rev: <a tag or commit>
#       hooks:
#         - id: shadelab-check
- id: shadelab-check
  name: shadelab check
  description: Check GLSL 1.50 shader pairs (vsNAME.txt / fsNAME.txt, *.vert / *.frag) with naga and glslang.
  entry: shadelab check
  language: rust
  files: '(?i)(^|/)(vs|fs)[^/]*\.txt$|\.(vert|frag)$'
  pass_filenames: true
