//! `[vertex data]` -> [`VertexData`]: a header of columns
//! (`piglit_vertex/float/2 color/float/vec3 value/int/1`) and one row of
//! numbers per vertex.
//!
//! In: the section's lines with their numbers, comments stripped. Out: each
//! attribute's name, scalar kind and components, and every vertex's values
//! as 32-bit patterns, ready for a vertex buffer. Refuses: a malformed header,
//! a row with the wrong count of numbers, more than [`MAX_VERTICES`] rows.

use super::commands::{integer, ValueKind};

/// More rows than this is refused as absurd.
pub const MAX_VERTICES: usize = 1 << 20;

/// One column group of the header: an attribute.
#[derive(Debug, Clone, PartialEq)]
pub struct Attribute {
    pub name: String,
    pub kind: ValueKind,
    /// 1 to 4.
    pub components: usize,
}

/// The table: attributes, and per vertex each attribute's components.
#[derive(Debug, Clone, PartialEq)]
pub struct VertexData {
    pub attributes: Vec<Attribute>,
    /// One entry per vertex: the bits of every column, in header order.
    pub rows: Vec<Vec<u32>>,
}

fn attribute(word: &str) -> Option<Attribute> {
    let mut parts = word.split('/');
    let name = parts.next()?.to_string();
    let ty = parts.next()?;
    let count = parts.next()?;
    if parts.next().is_some() || name.is_empty() {
        return None;
    }
    let kind = match ty {
        "float" => ValueKind::Float,
        "int" => ValueKind::Int,
        "uint" => ValueKind::UInt,
        _ => return None,
    };
    let digits = count.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    let components = digits
        .parse::<usize>()
        .ok()
        .filter(|n| (1..=4).contains(n))?;
    Some(Attribute {
        name,
        kind,
        components,
    })
}

impl VertexData {
    /// Parses the section; `lines` are `(line number, text)`.
    pub fn parse(lines: &[(usize, &str)]) -> Result<VertexData, (usize, String)> {
        let mut rows_in = lines.iter().filter(|(_, l)| !l.is_empty());
        let Some((header_line, header)) = rows_in.next() else {
            return Ok(VertexData {
                attributes: Vec::new(),
                rows: Vec::new(),
            });
        };
        let attributes = header
            .split_whitespace()
            .map(|w| {
                attribute(w).ok_or_else(|| {
                    (
                        *header_line,
                        format!("`{w}` is not NAME/TYPE/COMPONENTS (e.g. piglit_vertex/float/2)"),
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let width: usize = attributes.iter().map(|a| a.components).sum();
        let kinds: Vec<ValueKind> = attributes
            .iter()
            .flat_map(|a| std::iter::repeat_n(a.kind, a.components))
            .collect();
        let mut rows = Vec::new();
        for (n, line) in rows_in {
            if rows.len() == MAX_VERTICES {
                return Err((*n, format!("more than {MAX_VERTICES} vertices")));
            }
            let values: Vec<&str> = line.split_whitespace().collect();
            if values.len() != width {
                return Err((
                    *n,
                    format!(
                        "{} values where the header has {width} columns",
                        values.len()
                    ),
                ));
            }
            let row = values
                .iter()
                .zip(&kinds)
                .map(|(v, k)| scalar_bits(v, *k))
                .collect::<Option<Vec<u32>>>()
                .ok_or_else(|| (*n, format!("`{line}` has a value that is not a number")))?;
            rows.push(row);
        }
        Ok(VertexData { attributes, rows })
    }

    /// The column range of attribute `i` in a row.
    pub fn columns(&self, i: usize) -> std::ops::Range<usize> {
        let start: usize = self.attributes[..i].iter().map(|a| a.components).sum();
        start..start + self.attributes[i].components
    }
}

fn scalar_bits(text: &str, kind: ValueKind) -> Option<u32> {
    match kind {
        ValueKind::Float => text.parse::<f32>().ok().map(f32::to_bits),
        // As shader_runner's strtol/strtoul with base 0: `-0x3e433294` too.
        ValueKind::Int | ValueKind::UInt => integer(text).ok().map(|v| v as u32),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_and_rows() {
        let d = VertexData::parse(&[
            (2, "piglit_vertex/float/2 value/int/1"),
            (3, "-1 -1 7"),
            (4, ""),
            (5, "1 -1 -2"),
        ])
        .unwrap();
        assert_eq!(d.attributes.len(), 2);
        assert_eq!(d.rows.len(), 2);
        assert_eq!(d.columns(1), 2..3);
        assert_eq!(d.rows[1][2], (-2i32) as u32);
        assert_eq!(d.rows[0][0], (-1.0f32).to_bits());
        let hex = VertexData::parse(&[(1, "v/int/2"), (2, "0x10 -0x10")]).unwrap();
        assert_eq!(hex.rows[0], [16, (-16i32) as u32]);
        let vec3 = VertexData::parse(&[(1, "color/float/vec3"), (2, "1 2 3")]).unwrap();
        assert_eq!(vec3.attributes[0].components, 3);
    }

    #[test]
    fn bad_rows_name_their_line() {
        let e = VertexData::parse(&[(2, "v/float/2"), (3, "1 2 3")]).unwrap_err();
        assert_eq!(e.0, 3);
        let e = VertexData::parse(&[(2, "v/double/2")]).unwrap_err();
        assert_eq!(e.0, 2);
        assert!(VertexData::parse(&[(2, "v/float/5")]).is_err());
    }
}
