//! Constant initialisers of loose uniforms (`uniform vec3 k = vec3(0.5) * 2.0;`),
//! evaluated to the value the runner uploads as the parameter's default.
//!
//! In: the syntax tree of one initialiser and the uniform's type (and, for an array,
//! its declared size). Out: its scalar components in column-major order,
//! element after element. Refuses (returns `None`): anything but
//! literals, constructors, unary and binary `+ - * /`, and a value whose
//! shape does not fit the type.

use std::collections::HashMap;

use super::declarations::{ArraySpec, BlockMember, Item, Storage, Tokens};
use super::syntax::{Array, Expr};
use crate::interface::{GlslType, ScalarKind};

/// Named constants an expression may read (the global `const int`s declared
/// before it): name -> value. Macros are already expanded (`preprocess`).
pub type Macros = HashMap<String, String>;

/// Array sizes that are constant expressions rather than literals
/// (`uniform vec2 o[FILTER_SIZE];`, `float a[N * 2];` after `const int N = 4;`):
/// each [`ArraySpec::len`] the parse left empty, evaluated with the global
/// `const int`s declared before it.
pub fn resolve_array_sizes(items: &mut [Item], t: &Tokens) {
    let mut known = Macros::new();
    let members = |list: &mut [BlockMember], known: &Macros| {
        for m in list {
            resolve(m.array.as_mut(), t, known);
        }
    };
    for item in items.iter_mut() {
        match item {
            Item::Decl(d) => {
                for x in &mut d.declarators {
                    resolve(x.array.as_mut(), t, &known);
                }
                members(&mut d.struct_members, &known);
                if let Some(b) = d.block.as_mut() {
                    members(&mut b.members, &known);
                }
                if d.storage != Storage::Const || !matches!(d.ty.as_str(), "int" | "uint") {
                    continue;
                }
                for x in d.declarators.iter().filter(|x| x.array.is_none()) {
                    if let Some(n) = x.init.as_ref().and_then(|e| integer(t, &known, e)) {
                        known.insert(x.name.clone(), n.to_string());
                    }
                }
            }
            Item::Struct(Some(def)) => members(&mut def.members, &known),
            _ => {}
        }
    }
}

fn resolve(spec: Option<&mut ArraySpec>, t: &Tokens, known: &Macros) {
    if let Some(spec) = spec.filter(|s| s.len.is_none()) {
        spec.len = spec
            .size
            .as_ref()
            .and_then(|e| integer(t, known, e))
            .and_then(|n| u32::try_from(n).ok())
            .filter(|&n| n > 0);
    }
}

/// An integer constant expression over `known` (literals, names, + - * /).
fn integer(t: &Tokens, known: &Macros, e: &Expr) -> Option<i64> {
    let v = Eval {
        t,
        known: Some(known),
    }
    .value(e)?;
    (v.int && v.comps.len() == 1).then(|| v.comps[0] as i64)
}

/// A constant value: components and whether they are integers.
#[derive(Debug, Clone)]
struct Value {
    comps: Vec<f64>,
    int: bool,
}

/// Evaluates a constant initialiser (literals, constructors, unary and binary
/// `+ - * /` componentwise) to the components of `ty`, or `None`.
pub fn evaluate(t: &Tokens, e: &Expr, ty: GlslType) -> Option<Vec<f64>> {
    let v = Eval::new(t).value(e)?;
    (v.comps.len() == ty.components()).then_some(v.comps)
}

/// Evaluates an array initialiser `T[N](e, ...)` or `T[](e, ...)` whose
/// elements are constants of `elem`: every element's components, element after
/// element, and the element count. `len`: the declared size where it is a
/// literal (the initialiser must have that many elements).
pub fn evaluate_array(
    t: &Tokens,
    e: &Expr,
    elem: GlslType,
    len: Option<u32>,
) -> Option<(Vec<f64>, u32)> {
    let eval = Eval::new(t);
    let (args, sized) = eval.array_constructor(e, elem.name())?;
    let count = args.len() as u32;
    let agrees = |n: Option<u32>| n.is_none_or(|n| n == count);
    (agrees(sized) && agrees(len)).then_some(())?;
    let mut comps = Vec::new();
    for a in args {
        let v = eval.value(a)?;
        (v.comps.len() == elem.components()).then_some(())?;
        comps.extend(construct(elem, &[v])?.comps);
    }
    Some((comps, count))
}

/// The type of a value an initialiser builds, for struct uniforms: a
/// scalar, vector or matrix, a sized array, or a struct of members in order.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Value(GlslType),
    Array(Box<Shape>, u32),
    Struct(String, Vec<Shape>),
}

/// Evaluates a constant initialiser of a struct, an array of structs or a
/// member of one (`S(9, 33.3, vec4[2](...))`, `S[2](S(...), S(...))`) to
/// its scalar components, member after member in declaration order, element
/// after element. Integer members take integer values only; float members
/// take either (GLSL 1.20's implicit conversion).
pub fn evaluate_shaped(t: &Tokens, e: &Expr, shape: &Shape) -> Option<Vec<f64>> {
    Eval::new(t).shaped(e, shape)
}

/// Evaluation over the syntax tree of an initialiser.
struct Eval<'t, 'a> {
    t: &'t Tokens<'a>,
    /// The named constants it may read (array sizes only).
    known: Option<&'t Macros>,
}

impl<'t, 'a> Eval<'t, 'a> {
    fn new(t: &'t Tokens<'a>) -> Self {
        Eval { t, known: None }
    }

    fn value(&self, e: &Expr) -> Option<Value> {
        let s = |k: usize| self.t.s(k);
        match e {
            Expr::Literal(k) => match s(*k) {
                "true" => Some(Value {
                    comps: vec![1.0],
                    int: true,
                }),
                "false" => Some(Value {
                    comps: vec![0.0],
                    int: true,
                }),
                number => parse_number(number),
            },
            Expr::Name(k) => macro_number(self.known?.get(s(*k))?),
            Expr::Paren { inner, .. } => self.value(inner),
            Expr::Prefix { op, operand } => {
                let mut v = self.value(operand)?;
                match s(*op) {
                    "-" => v.comps.iter_mut().for_each(|c| *c = -*c),
                    "+" => {}
                    _ => return None,
                }
                Some(v)
            }
            Expr::Binary { lhs, op, rhs } => {
                let f: fn(f64, f64) -> f64 = match s(*op) {
                    "+" => |a, b| a + b,
                    "-" => |a, b| a - b,
                    "*" => |a, b| a * b,
                    "/" => |a, b| a / b,
                    _ => return None,
                };
                combine(self.value(lhs)?, self.value(rhs)?, f, s(*op) == "/")
            }
            Expr::Call {
                callee,
                array: None,
                args,
                ..
            } => {
                let ty = match s(*callee) {
                    "float" => GlslType::Float,
                    "int" => GlslType::Int,
                    "uint" => GlslType::UInt,
                    "bool" => GlslType::Bool,
                    other => GlslType::from_name(other)?,
                };
                let values: Option<Vec<Value>> = args.iter().map(|a| self.value(a)).collect();
                construct(ty, &values.filter(|v| !v.is_empty())?)
            }
            _ => None,
        }
    }

    /// `T[N](args)` or `T[](args)` with `T` named `elem`: the arguments and
    /// the size written, if any.
    fn array_constructor<'e>(&self, e: &'e Expr, elem: &str) -> Option<(&'e [Expr], Option<u32>)> {
        let Expr::Call {
            callee,
            array: Some(Array { size, .. }),
            args,
            ..
        } = e
        else {
            return None;
        };
        (self.t.s(*callee) == elem).then_some(())?;
        let sized = match size.as_deref() {
            None => None,
            Some(Expr::Literal(k)) => {
                let v = parse_number(self.t.s(*k)).filter(|v| v.int)?;
                Some(v.comps[0] as u32)
            }
            Some(_) => return None,
        };
        Some((args, sized))
    }

    /// A value of `shape`: an expression of its type, or its constructor.
    fn shaped(&self, e: &Expr, shape: &Shape) -> Option<Vec<f64>> {
        match shape {
            Shape::Value(ty) => {
                let v = self.value(e)?;
                let float = ty.scalar_kind() == ScalarKind::Float;
                (v.comps.len() == ty.components() && (v.int || float)).then_some(())?;
                Some(construct(*ty, &[v])?.comps)
            }
            Shape::Array(elem, n) => {
                let name = match elem.as_ref() {
                    Shape::Value(ty) => ty.name(),
                    Shape::Struct(name, _) => name,
                    Shape::Array(..) => return None,
                };
                let (args, sized) = self.array_constructor(e, name)?;
                (sized.is_none_or(|s| s == *n) && args.len() == *n as usize).then_some(())?;
                self.each_shaped(args, std::iter::repeat_n(elem.as_ref(), args.len()))
            }
            Shape::Struct(name, members) => {
                let Expr::Call {
                    callee,
                    array: None,
                    args,
                    ..
                } = e
                else {
                    return None;
                };
                (self.t.s(*callee) == name && args.len() == members.len()).then_some(())?;
                self.each_shaped(args, members.iter())
            }
        }
    }

    /// The components of each argument as its shape, one after another.
    fn each_shaped<'s>(
        &self,
        args: &[Expr],
        shapes: impl Iterator<Item = &'s Shape>,
    ) -> Option<Vec<f64>> {
        let mut comps = Vec::new();
        for (a, shape) in args.iter().zip(shapes) {
            comps.extend(self.shaped(a, shape)?);
        }
        Some(comps)
    }
}

/// A macro body that is one number, with an optional sign.
fn macro_number(body: &str) -> Option<Value> {
    let (negative, digits) = match body.strip_prefix('-') {
        Some(rest) => (true, rest.trim_start()),
        None => (false, body.strip_prefix('+').unwrap_or(body).trim_start()),
    };
    let mut v = parse_number(digits)?;
    if negative {
        v.comps.iter_mut().for_each(|c| *c = -*c);
    }
    Some(v)
}

fn parse_number(tok: &str) -> Option<Value> {
    let lower = tok.to_ascii_lowercase();
    if let Some(hex) = lower.strip_prefix("0x") {
        let digits = hex.trim_end_matches('u');
        return Some(Value {
            comps: vec![u64::from_str_radix(digits, 16).ok()? as f64],
            int: true,
        });
    }
    let is_float = lower.contains(['.', 'e']) || lower.ends_with('f');
    let digits = lower.trim_end_matches(['u', 'f', 'l']);
    let v: f64 = digits.parse().ok()?;
    Some(Value {
        comps: vec![v],
        int: !is_float,
    })
}

fn combine(a: Value, b: Value, f: impl Fn(f64, f64) -> f64, divide: bool) -> Option<Value> {
    let int = a.int && b.int;
    let n = match (a.comps.len(), b.comps.len()) {
        (x, y) if x == y => x,
        (1, y) => y,
        (x, 1) => x,
        _ => return None,
    };
    // Matrix products are not componentwise; only vectors and scalars here.
    if n > 4 {
        return None;
    }
    let get = |v: &Value, i: usize| {
        if v.comps.len() == 1 {
            v.comps[0]
        } else {
            v.comps[i]
        }
    };
    let mut comps = Vec::with_capacity(n);
    for i in 0..n {
        let (x, y) = (get(&a, i), get(&b, i));
        if divide && int && y == 0.0 {
            return None;
        }
        let r = f(x, y);
        comps.push(if divide && int { r.trunc() } else { r });
    }
    Some(Value { comps, int })
}

fn construct(ty: GlslType, args: &[Value]) -> Option<Value> {
    let n = ty.components();
    let flat: Vec<f64> = args.iter().flat_map(|a| a.comps.iter().copied()).collect();
    let mut comps = if args.len() == 1 && args[0].comps.len() == 1 {
        let x = args[0].comps[0];
        if ty.columns() > 1 {
            // A scalar makes a diagonal matrix (column-major: column i / rows).
            let r = ty.rows();
            (0..n)
                .map(|i| if i / r == i % r { x } else { 0.0 })
                .collect()
        } else {
            vec![x; n]
        }
    } else if flat.len() >= n && (ty.columns() == 1 || flat.len() == n) {
        flat[..n].to_vec()
    } else {
        return None;
    };
    let int = match ty.scalar_kind() {
        crate::interface::ScalarKind::Float => false,
        crate::interface::ScalarKind::Bool => {
            comps
                .iter_mut()
                .for_each(|c| *c = if *c != 0.0 { 1.0 } else { 0.0 });
            true
        }
        _ => {
            comps.iter_mut().for_each(|c| *c = c.trunc());
            true
        }
    };
    Some(Value { comps, int })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::adapt::lex::tokenize;

    fn tree(t: &Tokens) -> Option<Expr> {
        crate::compiler::adapt::syntax::parse_expr(t, 0, t.toks.len() - 1)
    }

    fn eval(src: &str, ty: GlslType) -> Option<Vec<f64>> {
        let all = tokenize(src);
        let t = Tokens::new(src, &all);
        let known = Macros::from([("BIG".to_string(), "-1.5e3".to_string())]);
        let v = Eval {
            t: &t,
            known: Some(&known),
        }
        .value(&tree(&t)?)?;
        (v.comps.len() == ty.components()).then_some(v.comps)
    }

    #[test]
    fn evaluates_constant_initialisers() {
        assert_eq!(eval("32.0", GlslType::Float), Some(vec![32.0]));
        assert_eq!(eval("-1", GlslType::Float), Some(vec![-1.0]));
        assert_eq!(
            eval("vec3(1, 0.5, -2.0)", GlslType::Vec3),
            Some(vec![1.0, 0.5, -2.0])
        );
        assert_eq!(eval("vec3(0.25)", GlslType::Vec3), Some(vec![0.25; 3]));
        assert_eq!(
            eval("vec4(vec2(1.0, 2.0), 3.0, 4.0)", GlslType::Vec4),
            Some(vec![1.0, 2.0, 3.0, 4.0])
        );
        assert_eq!(
            eval("1.0 / 4.0 + 2.0 * 3.0", GlslType::Float),
            Some(vec![6.25])
        );
        assert_eq!(eval("7 / 2", GlslType::Int), Some(vec![3.0]));
        assert_eq!(eval("true", GlslType::Bool), Some(vec![1.0]));
        assert_eq!(
            eval("mat2(2.0)", GlslType::Mat2),
            Some(vec![2.0, 0.0, 0.0, 2.0])
        );
        assert_eq!(eval("1.5e1f", GlslType::Float), Some(vec![15.0]));
        // An object-like macro whose body is a number.
        assert_eq!(
            eval("vec2(BIG, 1)", GlslType::Vec2),
            Some(vec![-1500.0, 1.0])
        );
        assert_eq!(eval("F", GlslType::Float), None);
    }

    fn eval_array(src: &str, ty: GlslType, len: Option<u32>) -> Option<(Vec<f64>, u32)> {
        let all = tokenize(src);
        let t = Tokens::new(src, &all);
        evaluate_array(&t, &tree(&t)?, ty, len)
    }

    #[test]
    fn evaluates_array_initialisers() {
        assert_eq!(
            eval_array("float[](0, 1, 2.5)", GlslType::Float, None),
            Some((vec![0.0, 1.0, 2.5], 3))
        );
        assert_eq!(
            eval_array("vec2[2](vec2(1, 2), vec2(3.0))", GlslType::Vec2, Some(2)),
            Some((vec![1.0, 2.0, 3.0, 3.0], 2))
        );
        // The declared size and the initialiser's disagree; a scalar is not a vec2.
        assert_eq!(eval_array("float[2](1, 2)", GlslType::Float, Some(3)), None);
        assert_eq!(eval_array("float[3](1, 2)", GlslType::Float, None), None);
        assert_eq!(eval_array("vec2[](1.0)", GlslType::Vec2, None), None);
        assert_eq!(eval_array("int[](1, 2)", GlslType::Float, None), None);
    }

    #[test]
    fn refuses_what_it_cannot_evaluate() {
        assert_eq!(eval("sin(1.0)", GlslType::Float), None);
        assert_eq!(eval("vec3(1.0, 2.0)", GlslType::Vec3), None);
        assert_eq!(eval("other", GlslType::Float), None);
        assert_eq!(eval("1.0 1.0", GlslType::Float), None);
        assert_eq!(eval("vec3(1.0)", GlslType::Float), None);
        assert_eq!(eval("1 / 0", GlslType::Int), None);
    }
}
