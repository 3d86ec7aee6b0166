//! Name resolution by scope: what each identifier of a stage is.
//!
//! GLSL's rules (1.50, section 4.2.2): a compound statement, a `for`
//! statement (its header included), a `while` condition's declaration and a
//! function's parameters open scopes; a declared name is in scope from the
//! end of its own declarator (`float x = x;` reads the outer `x`); an inner
//! name hides an outer one.
//!
//! In: the stage's tokens and global items. Out: [`Names`], one [`Binding`]
//! per token.

use std::collections::{HashMap, HashSet};

use super::{parse_body, Body, Condition, Declarator, Expr, ParseError, Stmt, Tok, TypeSpec};
use crate::compiler::adapt::declarations::{Item, Tokens};

/// Where a name is declared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    Global,
    Parameter,
    Local,
}

/// What scope resolution says one identifier token is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// Not read as a name: a keyword, punctuation, a global initialiser, or
    /// a body that did not parse.
    Unresolved,
    /// The name a declaration introduces.
    Declares(Scope),
    /// A use of the parameter or local declared at this token.
    Local(Tok),
    /// A use that no parameter or local hides: a global, a function, a
    /// built-in variable, or a name nothing declares.
    Global,
    /// A struct member or swizzle: after `.`, or in a struct's definition.
    Member,
    /// A type: a constructor or the type of a declaration.
    Type,
}

/// The bindings of every token of a stage.
#[derive(Debug, Default)]
pub struct Names {
    of: Vec<Binding>,
    /// The bodies that did not parse, each with where and what was expected.
    pub unparsed: Vec<ParseError>,
}

impl Names {
    pub fn get(&self, i: Tok) -> Binding {
        self.of.get(i).copied().unwrap_or(Binding::Unresolved)
    }

    pub fn is_declaration(&self, i: Tok) -> bool {
        matches!(self.get(i), Binding::Declares(_))
    }

    /// Whether token `i` declares or uses a parameter or local: a name no
    /// global rule may touch.
    pub fn is_local(&self, i: Tok) -> bool {
        matches!(
            self.get(i),
            Binding::Local(_) | Binding::Declares(Scope::Parameter | Scope::Local)
        )
    }

    /// Whether token `i` declares or uses a parameter.
    pub fn is_parameter(&self, i: Tok) -> bool {
        match self.get(i) {
            Binding::Declares(Scope::Parameter) => true,
            Binding::Local(d) => self.get(d) == Binding::Declares(Scope::Parameter),
            _ => false,
        }
    }
}

/// Parses every function body of the stage and resolves its names: the
/// bodies that parsed, in order, and the names.
pub fn resolve(t: &Tokens, items: &[Item]) -> (Vec<Body>, Names) {
    let mut structs: HashSet<&str> = (1..t.toks.len())
        .filter(|&k| t.s(k - 1) == "struct" && t.is_ident(k))
        .map(|k| t.s(k))
        .collect();
    let mut r = Resolver {
        t,
        of: vec![Binding::Unresolved; t.toks.len()],
        scopes: Vec::new(),
        structs: HashSet::new(),
    };
    let mut unparsed = Vec::new();
    let mut bodies = Vec::new();
    for item in items {
        match item {
            Item::Decl(d) => {
                r.of[d.ty_tok.min(t.toks.len().saturating_sub(1))] = Binding::Type;
                let names = d.declarators.iter().map(|n| &n.name_span);
                let members = d.block.iter().flat_map(|b| &b.members);
                for span in names.chain(members.map(|m| &m.name_span)) {
                    if let Some(k) = token_at(t, span.start) {
                        r.of[k] = Binding::Declares(Scope::Global);
                    }
                }
            }
            Item::Function(f) => {
                r.of[f.name_tok] = Binding::Declares(Scope::Global);
                for p in &f.params {
                    r.of[p.ty_tok] = Binding::Type;
                    if let Some(k) = p.name_tok {
                        r.of[k] = Binding::Declares(Scope::Parameter);
                    }
                }
                let Some((open, close)) = f.body else {
                    continue;
                };
                match parse_body(t, open, close, &mut structs) {
                    Ok(body) => bodies.push((f, body)),
                    Err(e) => unparsed.push(e),
                }
            }
            Item::Struct(Some(def)) => {
                r.of[(def.first + 1).min(t.toks.len() - 1)] = Binding::Type;
                for m in &def.members {
                    if let Some(k) = token_at(t, m.name_span.start) {
                        r.of[k] = Binding::Member;
                    }
                }
            }
            Item::Struct(None) | Item::Other => {}
        }
    }
    r.structs = structs;
    for (f, body) in &bodies {
        let params = f
            .params
            .iter()
            .filter_map(|p| Some((t.s(p.name_tok?), p.name_tok?)))
            .collect();
        r.scopes = vec![params];
        r.block(&body.stmts);
    }
    let bodies = bodies.into_iter().map(|(_, b)| b).collect();
    (bodies, Names { of: r.of, unparsed })
}

/// The token that starts at byte `at`.
fn token_at(t: &Tokens, at: usize) -> Option<Tok> {
    t.toks.binary_search_by_key(&at, |tok| tok.span.start).ok()
}

struct Resolver<'t, 'a> {
    t: &'t Tokens<'a>,
    of: Vec<Binding>,
    scopes: Vec<HashMap<&'a str, Tok>>,
    structs: HashSet<&'a str>,
}

impl<'a> Resolver<'_, 'a> {
    fn declare(&mut self, tok: Tok) {
        self.of[tok] = Binding::Declares(Scope::Local);
        if let Some(scope) = self.scopes.last_mut() {
            scope.insert(self.t.s(tok), tok);
        }
    }

    fn use_name(&mut self, tok: Tok) {
        let word = self.t.s(tok);
        let local = self.scopes.iter().rev().find_map(|s| s.get(word));
        self.of[tok] = local.map_or(Binding::Global, |&d| Binding::Local(d));
    }

    /// Statements in a scope of their own.
    fn block(&mut self, stmts: &[Stmt]) {
        self.scopes.push(HashMap::new());
        for s in stmts {
            self.stmt(s);
        }
        self.scopes.pop();
    }

    fn scoped(&mut self, s: &Stmt) {
        self.block(std::slice::from_ref(s));
    }

    fn stmt(&mut self, s: &Stmt) {
        match s {
            Stmt::Block { stmts, .. } => self.block(stmts),
            Stmt::Decl(d) => {
                self.type_spec(&d.ty);
                for n in &d.declarators {
                    self.declarator(n);
                }
            }
            Stmt::Expr { expr, .. } => self.expr(expr),
            Stmt::Empty(_) => {}
            Stmt::If {
                cond,
                then,
                otherwise,
                ..
            } => {
                self.expr(cond);
                self.scoped(then);
                if let Some(o) = otherwise {
                    self.scoped(o);
                }
            }
            Stmt::While { cond, body, .. } => {
                self.scopes.push(HashMap::new());
                self.condition(cond);
                self.scoped(body);
                self.scopes.pop();
            }
            Stmt::DoWhile { body, cond, .. } => {
                self.scoped(body);
                self.expr(cond);
            }
            Stmt::For {
                init,
                cond,
                step,
                body,
                ..
            } => {
                self.scopes.push(HashMap::new());
                self.stmt(init);
                if let Some(c) = cond {
                    self.condition(c);
                }
                if let Some(e) = step {
                    self.expr(e);
                }
                self.scoped(body);
                self.scopes.pop();
            }
            Stmt::Switch { value, stmts, .. } => {
                self.expr(value);
                self.block(stmts);
            }
            Stmt::Label { value, .. } | Stmt::Jump { value, .. } => {
                if let Some(v) = value {
                    self.expr(v);
                }
            }
        }
    }

    fn condition(&mut self, c: &Condition) {
        match c {
            Condition::Expr(e) => self.expr(e),
            Condition::Decl { ty, name, init } => {
                self.type_spec(ty);
                self.expr(init);
                self.declare(*name);
            }
        }
    }

    fn type_spec(&mut self, ty: &TypeSpec) {
        self.of[ty.name] = Binding::Type;
        if let Some(size) = ty.array.as_ref().and_then(|a| a.size.as_deref()) {
            self.expr(size);
        }
        for (member_ty, names) in &ty.members {
            self.type_spec(member_ty);
            for n in names {
                self.of[n.name] = Binding::Member;
                if let Some(size) = n.array.as_ref().and_then(|a| a.size.as_deref()) {
                    self.expr(size);
                }
            }
        }
    }

    /// A declarator's size and initialiser are read before its name is in
    /// scope.
    fn declarator(&mut self, n: &Declarator) {
        if let Some(size) = n.array.as_ref().and_then(|a| a.size.as_deref()) {
            self.expr(size);
        }
        if let Some(init) = &n.init {
            self.expr(init);
        }
        self.declare(n.name);
    }

    fn expr(&mut self, e: &Expr) {
        e.walk(&mut |x| match x {
            Expr::Name(t) => self.use_name(*t),
            Expr::Call { callee, .. } => {
                let word = self.t.s(*callee);
                if super::is_builtin_type(word) || self.structs.contains(word) {
                    self.of[*callee] = Binding::Type;
                } else {
                    self.use_name(*callee);
                }
            }
            Expr::Method { name, .. } | Expr::Field { name, .. } => {
                self.of[*name] = Binding::Member;
            }
            _ => {}
        });
    }
}
