//! OBJ files: a line-by-line check, then tobj.
//!
//! In: the text of an OBJ file (read from disk, or one of the embedded assets) and
//! the folder its `mtllib` files are relative to. Out: a [`LoadedModel`], triangulated
//! and single-indexed, with colours (vertex colour, else the material's Kd, else
//! [`DEFAULT_COLOR`]) and normals (the file's, else computed). Refuses what tobj
//! would refuse or silently get wrong, with the line: the check runs first because
//! tobj's errors carry no line number and tobj does not look at the numbers.

use super::{
    smooth_normals, IndexKind, LoadedModel, Mesh, ModelError, ModelOptions, ModelWarning, Vertex,
    DEFAULT_COLOR,
};
use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// Reads and loads an OBJ file from disk.
pub(super) fn load_file(path: &Path, opts: &ModelOptions) -> Result<LoadedModel, ModelError> {
    let bytes =
        crate::input::read(path, crate::input::Kind::Model).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    let text = std::str::from_utf8(&bytes).map_err(|e| ModelError::Malformed {
        path: path.to_path_buf(),
        line: 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count(),
        message: "not UTF-8 text; is this an OBJ file?".to_string(),
    })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_string());
    let folder = path.parent().map(Path::to_path_buf);
    load_text(path, &name, text, folder.as_deref(), opts)
}

/// Loads OBJ text. `path` is only for messages; `material_dir` is where `mtllib`
/// names are looked up (`None`: the text has no material files beside it).
pub(super) fn load_text(
    path: &Path,
    name: &str,
    text: &str,
    material_dir: Option<&Path>,
    opts: &ModelOptions,
) -> Result<LoadedModel, ModelError> {
    // A Windows editor's byte-order mark is not part of the first line.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let scan = Scan::run(path, text)?;
    let mut warnings = check_scan(path, &scan, opts)?;
    let (models, materials) = parse(path, text, material_dir, &scan, &mut warnings)?;
    let (mut vertices, indices, needs_normal) =
        single_indexed(path, &models, &materials, &mut warnings);
    compute_missing_normals(path, &mut vertices, &indices, &needs_normal, &mut warnings);
    if indices.is_empty() {
        return Err(ModelError::NoFaces {
            path: path.to_path_buf(),
        });
    }
    Ok(LoadedModel {
        mesh: Mesh::fitted(name, vertices, indices),
        warnings,
    })
}

/// What the line-by-line check found that refuses the file (no faces, too
/// many) or is worth a warning (normals of zero length).
fn check_scan(
    path: &Path,
    scan: &Scan,
    opts: &ModelOptions,
) -> Result<Vec<ModelWarning>, ModelError> {
    if scan.triangles == 0 {
        return Err(ModelError::NoFaces {
            path: path.to_path_buf(),
        });
    }
    if scan.triangles > opts.max_triangles {
        return Err(ModelError::TooManyTriangles {
            path: path.to_path_buf(),
            count: scan.triangles,
            limit: opts.max_triangles,
        });
    }
    let mut warnings = Vec::new();
    if let Some(first_line) = scan.first_zero_normal {
        warnings.push(ModelWarning::ZeroLengthNormals {
            path: path.to_path_buf(),
            count: scan.zero_normals,
            first_line,
        });
    }
    Ok(warnings)
}

/// tobj on the text, triangulated and single-indexed, with its material
/// libraries: one that fails means no materials at all (and a warning), and a
/// `usemtl` no library defines is a warning.
fn parse(
    path: &Path,
    text: &str,
    material_dir: Option<&Path>,
    scan: &Scan,
    warnings: &mut Vec<ModelWarning>,
) -> Result<(Vec<tobj::Model>, Vec<tobj::Material>), ModelError> {
    let load_options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        // Points and lines are not surfaces; drawn as triangles they would be
        // degenerate ones.
        ignore_points: true,
        ignore_lines: true,
    };
    // tobj's material errors say neither file nor line; the loader keeps its own.
    let material_problem = RefCell::new(None);
    let (models, materials) =
        tobj::load_obj_buf(&mut text.as_bytes(), &load_options, |mtl: &Path| {
            let library = read_mtl(material_dir, mtl).and_then(|(file, text)| {
                // tobj drops a library's error when another library loads: kept here.
                tobj::load_mtl_buf(&mut text.as_bytes())
                    .map_err(|e| format!("{}: {e}", file.display()))
            });
            library.map_err(|message| {
                material_problem.borrow_mut().get_or_insert(message);
                tobj::LoadError::MaterialParseError
            })
        })
        .map_err(|source| ModelError::Obj {
            path: path.to_path_buf(),
            source,
        })?;
    let mut materials = materials.unwrap_or_default();
    if let Some(message) = material_problem.into_inner() {
        warnings.push(ModelWarning::Materials {
            path: path.to_path_buf(),
            message,
        });
        // One library failed: none is used, so a model's colours do not depend on
        // which of its libraries happened to load.
        materials.clear();
    } else {
        for (name, line) in &scan.materials_used {
            if !materials.iter().any(|m| &m.name == name) {
                warnings.push(ModelWarning::UnknownMaterial {
                    path: path.to_path_buf(),
                    line: *line,
                    name: name.clone(),
                });
            }
        }
    }
    Ok((models, materials))
}

/// tobj's models as one vertex and index list, with colours (the vertex's, else
/// the material's Kd, else the default) and texture coordinates; also which
/// vertices had no normal in the file.
fn single_indexed(
    path: &Path,
    models: &[tobj::Model],
    materials: &[tobj::Material],
    warnings: &mut Vec<ModelWarning>,
) -> (Vec<Vertex>, Vec<u32>, Vec<bool>) {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    // Vertices of models (tobj splits objects, groups and materials) without normals
    // in the file; their normals are computed over the whole mesh at once, so a
    // model split by `usemtl` is lit as one surface.
    let mut needs_normal = Vec::new();
    let mut warn_once = |warning: ModelWarning| {
        if !warnings.contains(&warning) {
            warnings.push(warning);
        }
    };
    for model in models {
        let m = &model.mesh;
        let count = m.positions.len() / 3;
        let base = vertices.len() as u32;
        let kd = m
            .material_id
            .and_then(|id| materials.get(id))
            .and_then(|mat| mat.diffuse)
            .unwrap_or(DEFAULT_COLOR);
        let has_normals = m.normals.len() == m.positions.len();
        let has_colors = m.vertex_color.len() == m.positions.len();
        let has_texcoords = m.texcoords.len() / 2 == count;
        if !m.normals.is_empty() && !has_normals {
            warn_once(ModelWarning::PartialNormals {
                path: path.to_path_buf(),
            });
        }
        if !m.texcoords.is_empty() && !has_texcoords {
            warn_once(ModelWarning::PartialTexcoords {
                path: path.to_path_buf(),
            });
        }
        for i in 0..count {
            let triple = |v: &[f32]| [v[3 * i], v[3 * i + 1], v[3 * i + 2]];
            // OBJ puts v = 0 at the bottom of the image; the runner's textures have
            // row 0 (v = 0) at the top.
            let texcoord = if has_texcoords {
                [m.texcoords[2 * i], 1.0 - m.texcoords[2 * i + 1]]
            } else {
                [0.0, 0.0]
            };
            vertices.push(Vertex {
                position: triple(&m.positions),
                normal: if has_normals {
                    triple(&m.normals)
                } else {
                    [0.0; 3]
                },
                color: if has_colors {
                    triple(&m.vertex_color)
                } else {
                    kd
                },
                in_parameter: [0.0, 0.0],
                texcoord,
            });
            needs_normal.push(!has_normals);
        }
        indices.extend(m.indices.iter().map(|&i| base + i));
    }
    (vertices, indices, needs_normal)
}

/// Smooth normals for the vertices the file gave none, over the whole mesh;
/// vertices only zero-area triangles touch are a warning.
fn compute_missing_normals(
    path: &Path,
    vertices: &mut [Vertex],
    indices: &[u32],
    needs_normal: &[bool],
    warnings: &mut Vec<ModelWarning>,
) {
    if !needs_normal.iter().any(|&n| n) {
        return;
    }
    let positions: Vec<[f32; 3]> = vertices.iter().map(|v| v.position).collect();
    let (normals, degenerate) = smooth_normals(&positions, indices);
    for ((v, n), needs) in vertices.iter_mut().zip(normals).zip(needs_normal) {
        if *needs {
            v.normal = n;
        }
    }
    if degenerate > 0 {
        warnings.push(ModelWarning::DegenerateVertices {
            path: path.to_path_buf(),
            count: degenerate,
        });
    }
}

/// Reads the text of a material library named by `mtllib`, relative to `dir`, and
/// checks its colour lines: tobj panics on a `Kd` with fewer than three numbers.
/// Errors name the library file (and the line, where the check found it).
fn read_mtl(dir: Option<&Path>, name: &Path) -> Result<(PathBuf, String), String> {
    let Some(dir) = dir else {
        return Err(format!(
            "{}: no material files beside this model",
            name.display()
        ));
    };
    let file = dir.join(name);
    let text = crate::input::read_text(&file, crate::input::Kind::Material)
        .map_err(|e| format!("{}: cannot read: {e}", file.display()))?;
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    };
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next() {
            let numbers: Vec<Option<f32>> = words
                .take(3)
                .map(|w| w.parse::<f32>().ok().filter(|x| x.is_finite()))
                .collect();
            if numbers.len() < 3 || numbers.iter().any(Option::is_none) {
                return Err(format!(
                    "{}:{}: `{key}` needs three finite numbers",
                    file.display(),
                    n + 1
                ));
            }
        }
    }
    Ok((file, text))
}

/// What the line-by-line check found.
struct Scan {
    triangles: usize,
    zero_normals: usize,
    first_zero_normal: Option<usize>,
    /// Each `usemtl` name, with the line it first appears on.
    materials_used: Vec<(String, usize)>,
}

impl Scan {
    /// Pass 1 checks every number and counts each kind of element; positive
    /// face indices may point forward (tobj resolves them after reading the
    /// whole file), so pass 2 checks the faces against the final counts.
    fn run(path: &Path, text: &str) -> Result<Scan, ModelError> {
        let mut c = Checker {
            path: path.to_path_buf(),
            line: 0,
        };
        let mut pass = Numbers::default();
        for (n, line) in text.lines().enumerate() {
            c.line = n + 1;
            let mut words = line.split_whitespace();
            match words.next() {
                Some("v") => pass.vertex(&c, Fields::of(words))?,
                Some("vt") => pass.texcoord(&c, Fields::of(words))?,
                Some("vn") => pass.normal(&c, Fields::of(words))?,
                Some("usemtl") => pass.usemtl(&c, line)?,
                _ => {}
            }
        }
        let triangles = faces(&mut c, text, pass.counts)?;
        Ok(Scan {
            triangles,
            zero_normals: pass.zero_normals,
            first_zero_normal: pass.first_zero_normal,
            materials_used: pass.materials_used,
        })
    }
}

/// What pass 1 has seen so far.
#[derive(Default)]
struct Numbers {
    /// Positions, texture coordinates, normals.
    counts: [usize; 3],
    /// Whether the first vertex had a colour, and its line: all or none must.
    colored: Option<(bool, usize)>,
    zero_normals: usize,
    first_zero_normal: Option<usize>,
    materials_used: Vec<(String, usize)>,
}

impl Numbers {
    /// `v x y z [w | r g b]`: finite numbers, a w that keeps the position
    /// finite, colours on every vertex or none.
    fn vertex(&mut self, c: &Checker, fields: Fields) -> Result<(), ModelError> {
        if fields.count < 3 {
            return Err(c.malformed(format!(
                "a vertex needs three coordinates (`v x y z`), found {}",
                fields.count
            )));
        }
        let xyz = [
            c.number(fields.first[0], "vertex coordinate")?,
            c.number(fields.first[1], "vertex coordinate")?,
            c.number(fields.first[2], "vertex coordinate")?,
        ];
        let has_color = match fields.count {
            3 => false,
            4 => {
                let w = c.number(fields.first[3], "vertex w")?;
                if w == 0.0 || xyz.iter().any(|x| !(x / w).is_finite()) {
                    return Err(c.malformed(format!(
                        "vertex w `{}` makes the position infinite",
                        fields.first[3]
                    )));
                }
                false
            }
            6 => {
                for f in &fields.first[3..6] {
                    c.number(f, "vertex colour")?;
                }
                true
            }
            k => {
                return Err(c.malformed(format!(
                "a vertex has 3 coordinates, then optionally w or r g b; this one has {k} numbers"
            )))
            }
        };
        match self.colored {
            None => self.colored = Some((has_color, c.line)),
            Some((first, first_line)) if first != has_color => {
                let (with, without) = if first {
                    (first_line, c.line)
                } else {
                    (c.line, first_line)
                };
                return Err(c.malformed(format!(
                    "vertex colours on some vertices only: line {with} has r g b, line {without} has none"
                )));
            }
            Some(_) => {}
        }
        self.counts[0] += 1;
        Ok(())
    }

    /// `vt u v [w]`.
    fn texcoord(&mut self, c: &Checker, fields: Fields) -> Result<(), ModelError> {
        if fields.count < 2 {
            return Err(
                c.malformed("a texture coordinate needs two numbers (`vt u v`)".to_string())
            );
        }
        for f in &fields.first[..fields.count.min(3)] {
            c.number(f, "texture coordinate")?;
        }
        self.counts[1] += 1;
        Ok(())
    }

    /// `vn x y z`; one of zero length is counted for a warning.
    fn normal(&mut self, c: &Checker, fields: Fields) -> Result<(), ModelError> {
        if fields.count < 3 {
            return Err(c.malformed("a normal needs three numbers (`vn x y z`)".to_string()));
        }
        let mut length2 = 0.0f64;
        for f in &fields.first[..3] {
            let x = c.number(f, "normal component")? as f64;
            length2 += x * x;
        }
        if length2 == 0.0 {
            self.zero_normals += 1;
            self.first_zero_normal.get_or_insert(c.line);
        }
        self.counts[2] += 1;
        Ok(())
    }

    /// `usemtl NAME`, the name as tobj reads it: the rest of the line, spaces
    /// kept.
    fn usemtl(&mut self, c: &Checker, line: &str) -> Result<(), ModelError> {
        let name = line
            .trim()
            .split_once(char::is_whitespace)
            .map(|(_, n)| n.trim());
        match name {
            None | Some("") => Err(c.malformed("`usemtl` needs a material name".to_string())),
            Some(name) => {
                if !self.materials_used.iter().any(|(n, _)| n == name) {
                    self.materials_used.push((name.to_string(), c.line));
                }
                Ok(())
            }
        }
    }
}

/// Pass 2: every face and line corner resolves against the final counts (a
/// negative index against the elements seen so far); faces have three corners
/// or more. Returns the triangle count.
fn faces(c: &mut Checker, text: &str, counts: [usize; 3]) -> Result<usize, ModelError> {
    let mut triangles = 0usize;
    let mut seen = [0usize; 3];
    for (n, line) in text.lines().enumerate() {
        c.line = n + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => seen[0] += 1,
            Some("vt") => seen[1] += 1,
            Some("vn") => seen[2] += 1,
            Some(kw @ ("f" | "l")) => {
                let is_face = kw == "f";
                let mut corners = 0usize;
                for corner in words {
                    corners += 1;
                    let refs = c.corner(corner)?;
                    if is_face {
                        for (k, r) in refs.iter().enumerate() {
                            if let Some(index) = *r {
                                c.resolve(index, k, counts[k], seen[k])?;
                            }
                        }
                    }
                }
                if is_face && corners < 3 {
                    return Err(c.malformed(format!(
                        "a face needs at least three vertices, found {corners}"
                    )));
                }
                if is_face {
                    triangles = triangles.saturating_add(corners - 2);
                }
            }
            _ => {}
        }
    }
    Ok(triangles)
}

/// The first words of a line and how many there are, without allocating: the check
/// runs over every line of files with millions of them.
struct Fields<'a> {
    first: [&'a str; 7],
    count: usize,
}

impl<'a> Fields<'a> {
    fn of(words: std::str::SplitWhitespace<'a>) -> Fields<'a> {
        let mut fields = Fields {
            first: [""; 7],
            count: 0,
        };
        for w in words {
            if let Some(slot) = fields.first.get_mut(fields.count) {
                *slot = w;
            }
            fields.count += 1;
        }
        fields
    }
}

/// Makes errors at the current line.
struct Checker {
    path: PathBuf,
    line: usize,
}

const KINDS: [IndexKind; 3] = [IndexKind::Position, IndexKind::Texcoord, IndexKind::Normal];

impl Checker {
    fn malformed(&self, message: String) -> ModelError {
        ModelError::Malformed {
            path: self.path.clone(),
            line: self.line,
            message,
        }
    }

    /// A finite f32, as tobj will read it.
    fn number(&self, text: &str, what: &'static str) -> Result<f32, ModelError> {
        let x: f32 = text
            .parse()
            .map_err(|_| self.malformed(format!("{what} `{text}` is not a number")))?;
        if !x.is_finite() {
            return Err(ModelError::NonFinite {
                path: self.path.clone(),
                line: self.line,
                what,
                text: text.to_string(),
            });
        }
        Ok(x)
    }

    /// The indices of one face corner, `v`, `v/vt`, `v//vn` or `v/vt/vn`.
    fn corner(&self, text: &str) -> Result<[Option<i64>; 3], ModelError> {
        let shape_error = || {
            self.malformed(format!(
                "face corner `{text}` is not `v`, `v/vt`, `v//vn` or `v/vt/vn`"
            ))
        };
        let mut refs = [None; 3];
        for (k, part) in text.split('/').enumerate() {
            if k >= 3 || (k == 0 && part.is_empty()) {
                return Err(shape_error());
            }
            if part.is_empty() {
                continue;
            }
            let index: i64 = part.parse().map_err(|_| {
                self.malformed(format!("face corner `{text}`: `{part}` is not an index"))
            })?;
            if index == 0 {
                return Err(self.malformed(format!(
                    "face corner `{text}`: index 0, but OBJ indices start at 1 (or count back from -1)"
                )));
            }
            refs[k] = Some(index);
        }
        Ok(refs)
    }

    /// Checks a 1-based (or negative, relative) index against the `total` entries of
    /// its kind in the file, of which `before` come before this line.
    fn resolve(
        &self,
        index: i64,
        kind: usize,
        total: usize,
        before: usize,
    ) -> Result<(), ModelError> {
        let (ok, relative) = if index > 0 {
            (index as u64 <= total as u64, false)
        } else {
            (index.unsigned_abs() <= before as u64, true)
        };
        if ok {
            Ok(())
        } else {
            Err(ModelError::IndexOutOfRange {
                path: self.path.clone(),
                line: self.line,
                kind: KINDS[kind],
                index,
                count: if relative { before } else { total },
                relative,
            })
        }
    }
}
