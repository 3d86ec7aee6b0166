//! The syntax tree of a stage, and its names resolved by scope.
//!
//! In: the significant tokens of a preprocessed stage. Out: its global
//! items ([`parse_unit`], the types of `declarations.rs`), a [`Body`]
//! per function definition (statements and expressions whose spans are token
//! indices), and [`Names`]: for every identifier token, what scope resolution
//! says it is (a declaration, a use of a local or parameter and which one, a
//! use of something global, a member or swizzle after `.`, a type).
//!
//! Refuses nothing: a body it cannot parse (a syntax error, or nesting past
//! [`MAX_DEPTH`]) is left unresolved, its uses read as global, for the
//! compilers to report the error with their positions.

mod globals;
mod parse;
mod resolve;
#[cfg(test)]
mod tests;

pub use globals::parse_unit;
pub use parse::{parse_body, parse_expr, ParseError};
pub use resolve::{resolve, Binding, Names};

/// Token index into [`super::declarations::Tokens`].
pub type Tok = usize;

/// How deep statements and expressions may nest (the adapter refuses more
/// than `limits::MAX_NESTING` brackets before this; a chain of `if`s without
/// braces nests too). Ordinary shaders nest a few levels; a hostile
/// `((((...` would otherwise exhaust the stack of the parser, of every pass
/// over the tree and of its drop.
pub const MAX_DEPTH: usize = 200;

/// How long a chain of operators or postfixes may be (`a + b + ...`,
/// `v.x.x...`): it does not recurse in the parser but deepens the tree.
/// Twice what the adapter takes in one statement (`limits::MAX_OPERATORS`).
pub const MAX_CHAIN: usize = 2 * crate::compiler::adapt::limits::MAX_OPERATORS;

/// A function's body: `{`, its statements, `}`.
#[derive(Debug, Clone)]
pub struct Body {
    pub open: Tok,
    pub stmts: Vec<Stmt>,
    pub close: Tok,
}

/// Every node keeps its tokens, whether or not a pass reads them yet.
#[allow(dead_code)]
#[derive(Debug, Clone)]
pub enum Stmt {
    Block {
        open: Tok,
        stmts: Vec<Stmt>,
        close: Tok,
    },
    Decl(LocalDecl),
    Expr {
        expr: Expr,
        semi: Tok,
    },
    /// `;`, and `precision highp float;` (which declares nothing).
    Empty(Tok),
    If {
        kw: Tok,
        cond: Expr,
        then: Box<Stmt>,
        otherwise: Option<Box<Stmt>>,
    },
    While {
        kw: Tok,
        cond: Condition,
        body: Box<Stmt>,
    },
    DoWhile {
        kw: Tok,
        body: Box<Stmt>,
        cond: Expr,
        semi: Tok,
    },
    For {
        kw: Tok,
        init: Box<Stmt>,
        cond: Option<Condition>,
        step: Option<Expr>,
        body: Box<Stmt>,
    },
    Switch {
        kw: Tok,
        value: Expr,
        open: Tok,
        stmts: Vec<Stmt>,
        close: Tok,
    },
    /// `case VALUE:`, or `default:` (no value).
    Label {
        kw: Tok,
        value: Option<Expr>,
    },
    /// `return`, `break`, `continue`, `discard`.
    Jump {
        kw: Tok,
        value: Option<Expr>,
        semi: Tok,
    },
}

/// The condition of a `while` or `for`: an expression, or a declaration
/// whose name is in scope in the body (`while (bool go = f())`).
#[derive(Debug, Clone)]
pub enum Condition {
    Expr(Expr),
    Decl { ty: TypeSpec, name: Tok, init: Expr },
}

impl Condition {
    /// The expression tested: the condition, or the declaration's value.
    pub fn expr(&self) -> &Expr {
        match self {
            Condition::Expr(e) | Condition::Decl { init: e, .. } => e,
        }
    }
}

/// `const highp vec3 a = ..., b[2];`
#[derive(Debug, Clone)]
pub struct LocalDecl {
    pub first: Tok,
    pub ty: TypeSpec,
    pub declarators: Vec<Declarator>,
    pub semi: Tok,
}

#[derive(Debug, Clone)]
pub struct Declarator {
    pub name: Tok,
    pub array: Option<Array>,
    pub init: Option<Expr>,
}

/// `[N]` or `[]`.
#[allow(dead_code)]
#[derive(Debug, Clone)]
pub struct Array {
    pub open: Tok,
    pub size: Option<Box<Expr>>,
    pub close: Tok,
}

/// A type as written: its name token (a built-in type, a struct, or
/// `struct S {...}` defined in place), and an array part (`float[3]`).
#[derive(Debug, Clone)]
pub struct TypeSpec {
    pub name: Tok,
    pub array: Option<Array>,
    /// The members of a struct defined in place: (type, names).
    pub members: Vec<(TypeSpec, Vec<Declarator>)>,
}

#[derive(Debug, Clone)]
pub enum Expr {
    Name(Tok),
    Literal(Tok),
    /// A function call or a constructor (`vec3(...)`, `float[2](...)`):
    /// `callee` is the name or type token.
    Call {
        callee: Tok,
        array: Option<Array>,
        args: Vec<Expr>,
        close: Tok,
    },
    /// A method call on a value: `a.length()`.
    Method {
        base: Box<Expr>,
        name: Tok,
        close: Tok,
    },
    Index {
        base: Box<Expr>,
        index: Box<Expr>,
        close: Tok,
    },
    /// `.name`: a struct member or a swizzle.
    Field {
        base: Box<Expr>,
        name: Tok,
    },
    Prefix {
        op: Tok,
        operand: Box<Expr>,
    },
    Postfix {
        operand: Box<Expr>,
        op: Tok,
    },
    /// Every binary operator, assignments and `,` included.
    Binary {
        lhs: Box<Expr>,
        op: Tok,
        rhs: Box<Expr>,
    },
    Conditional {
        cond: Box<Expr>,
        then: Box<Expr>,
        otherwise: Box<Expr>,
    },
    Paren {
        open: Tok,
        inner: Box<Expr>,
        close: Tok,
    },
}

/// The assignment operators, `=` and the compound ones.
pub const ASSIGNMENT_OPERATORS: [&str; 11] = [
    "=", "+=", "-=", "*=", "/=", "%=", "<<=", ">>=", "&=", "|=", "^=",
];

impl Expr {
    /// The first and last token of the expression.
    pub fn tokens(&self) -> (Tok, Tok) {
        match self {
            Expr::Name(t) | Expr::Literal(t) => (*t, *t),
            Expr::Call { callee, close, .. } => (*callee, *close),
            Expr::Method { base, close, .. } => (base.tokens().0, *close),
            Expr::Index { base, close, .. } => (base.tokens().0, *close),
            Expr::Field { base, name } => (base.tokens().0, *name),
            Expr::Prefix { op, operand } => (*op, operand.tokens().1),
            Expr::Postfix { operand, op } => (operand.tokens().0, *op),
            Expr::Binary { lhs, rhs, .. } => (lhs.tokens().0, rhs.tokens().1),
            Expr::Conditional {
                cond, otherwise, ..
            } => (cond.tokens().0, otherwise.tokens().1),
            Expr::Paren { open, close, .. } => (*open, *close),
        }
    }
}

/// The built-in type names of GLSL 1.10 to 1.50 (and the 4.40 ones a
/// student may write, which the compilers then refuse with their message).
pub fn is_builtin_type(word: &str) -> bool {
    matches!(
        word,
        "void" | "bool" | "int" | "uint" | "float" | "double" | "atomic_uint"
    ) || is_vector_or_matrix(word)
        || [
            "sampler", "isampler", "usampler", "image", "iimage", "uimage",
        ]
        .iter()
        .any(|p| word.strip_prefix(p).is_some_and(is_sampler_suffix))
}

fn is_vector_or_matrix(word: &str) -> bool {
    let dims = |s: &str| matches!(s, "2" | "3" | "4");
    if let Some(rest) = ["vec", "bvec", "ivec", "uvec", "dvec"]
        .iter()
        .find_map(|p| word.strip_prefix(p))
    {
        return dims(rest);
    }
    if let Some(rest) = word
        .strip_prefix("mat")
        .or_else(|| word.strip_prefix("dmat"))
    {
        return match rest.split_once('x') {
            Some((c, r)) => dims(c) && dims(r),
            None => dims(rest),
        };
    }
    false
}

fn is_sampler_suffix(rest: &str) -> bool {
    let rest = rest.strip_suffix("Shadow").unwrap_or(rest);
    let rest = rest.strip_suffix("Array").unwrap_or(rest);
    let rest = rest.strip_suffix("MS").unwrap_or(rest);
    matches!(rest, "1D" | "2D" | "3D" | "Cube" | "2DRect" | "Buffer")
}

impl Body {
    /// The root of every expression in the body (an expression statement, a
    /// condition, an initialiser, ...), in order; [`Expr::walk`] visits
    /// what is inside one.
    pub fn each_root(&self, f: &mut impl FnMut(&Expr)) {
        for s in &self.stmts {
            s.each_root(f);
        }
    }

    /// Every statement in the body, outer before inner.
    pub fn each_stmt<'s>(&'s self, f: &mut impl FnMut(&'s Stmt)) {
        for s in &self.stmts {
            s.each_stmt(f);
        }
    }
}

impl Stmt {
    pub fn each_stmt<'s>(&'s self, f: &mut impl FnMut(&'s Stmt)) {
        f(self);
        match self {
            Stmt::Block { stmts, .. } | Stmt::Switch { stmts, .. } => {
                stmts.iter().for_each(|s| s.each_stmt(f))
            }
            Stmt::If {
                then, otherwise, ..
            } => {
                then.each_stmt(f);
                if let Some(o) = otherwise {
                    o.each_stmt(f);
                }
            }
            Stmt::While { body, .. } | Stmt::DoWhile { body, .. } => body.each_stmt(f),
            Stmt::For { init, body, .. } => {
                init.each_stmt(f);
                body.each_stmt(f);
            }
            Stmt::Decl(_)
            | Stmt::Expr { .. }
            | Stmt::Empty(_)
            | Stmt::Label { .. }
            | Stmt::Jump { .. } => {}
        }
    }

    /// The expressions directly in this statement and in those it holds.
    fn each_root(&self, f: &mut impl FnMut(&Expr)) {
        self.each_stmt(&mut |s| s.each_direct_root(f));
    }

    /// The expressions directly in this statement, not in the statements
    /// it holds: an expression statement's, a condition, an initialiser, a
    /// `for`'s step, a returned value.
    pub fn each_direct_root(&self, f: &mut impl FnMut(&Expr)) {
        match self {
            Stmt::Decl(d) => {
                for n in &d.declarators {
                    n.init.iter().for_each(&mut *f);
                }
            }
            Stmt::Expr { expr, .. } => f(expr),
            Stmt::If { cond, .. } | Stmt::DoWhile { cond, .. } => f(cond),
            Stmt::While { cond, .. } => f(cond.expr()),
            Stmt::For { cond, step, .. } => {
                cond.iter().map(Condition::expr).for_each(&mut *f);
                step.iter().for_each(&mut *f);
            }
            Stmt::Switch { value, .. } => f(value),
            Stmt::Label { value, .. } | Stmt::Jump { value, .. } => value.iter().for_each(&mut *f),
            Stmt::Block { .. } | Stmt::Empty(_) => {}
        }
    }
}

impl Expr {
    /// This expression and every one inside it, outer before inner.
    pub fn walk(&self, f: &mut impl FnMut(&Expr)) {
        f(self);
        match self {
            Expr::Name(_) | Expr::Literal(_) => {}
            Expr::Call { array, args, .. } => {
                if let Some(size) = array.as_ref().and_then(|a| a.size.as_deref()) {
                    size.walk(f);
                }
                args.iter().for_each(|a| a.walk(f));
            }
            Expr::Method { base, .. } | Expr::Field { base, .. } => base.walk(f),
            Expr::Index { base, index, .. } => {
                base.walk(f);
                index.walk(f);
            }
            Expr::Prefix { operand, .. } | Expr::Postfix { operand, .. } => operand.walk(f),
            Expr::Binary { lhs, rhs, .. } => {
                lhs.walk(f);
                rhs.walk(f);
            }
            Expr::Conditional {
                cond,
                then,
                otherwise,
            } => {
                cond.walk(f);
                then.walk(f);
                otherwise.walk(f);
            }
            Expr::Paren { inner, .. } => inner.walk(f),
        }
    }
}
