//! A recursive-descent parser of GLSL 1.10-1.50 function bodies: statements
//! by their first token, expressions by precedence climbing with GLSL's
//! thirteen levels (section 5.1 of the 1.50 specification).
//!
//! In: the tokens of one body, from its `{` to its `}`, and the struct names
//! declared so far (a type name starts a declaration; structs defined in the
//! body are added). Out: a [`Body`], or the first token it could not read.

use std::collections::HashSet;

use super::{
    is_builtin_type, Array, Body, Condition, Declarator, Expr, LocalDecl, Stmt, Tok, TypeSpec,
    ASSIGNMENT_OPERATORS, MAX_CHAIN, MAX_DEPTH,
};
use crate::compiler::adapt::declarations::Tokens;
use crate::compiler::adapt::lex::TokenKind;

/// The first token the parser could not read, and what it expected there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    pub at: Tok,
    pub expected: &'static str,
}

/// Parses the body whose braces are tokens `open` and `close`.
pub fn parse_body<'a>(
    t: &Tokens<'a>,
    open: Tok,
    close: Tok,
    structs: &mut HashSet<&'a str>,
) -> Result<Body, ParseError> {
    let mut p = Parser {
        t,
        i: open,
        end: close + 1,
        depth: 0,
        structs,
        hidden: Vec::new(),
    };
    let (open, stmts, close_tok) = p.block()?;
    if close_tok != close {
        return Err(p.error("the end of the function"));
    }
    Ok(Body { open, stmts, close })
}

/// The expression that is exactly tokens `first..=last`, or `None`
/// (`a[i + 1]`'s index, read where a rewrite works on tokens).
pub fn parse_expr(t: &Tokens, first: Tok, last: Tok) -> Option<Expr> {
    let mut structs = HashSet::new();
    let mut p = Parser {
        t,
        i: first,
        end: last + 1,
        depth: 0,
        structs: &mut structs,
        hidden: Vec::new(),
    };
    let e = p.expr(COMMA).ok()?;
    (p.i == p.end).then_some(e)
}

/// Words that are never a variable's name.
fn is_reserved(word: &str) -> bool {
    is_builtin_type(word)
        || matches!(
            word,
            "if" | "else"
                | "for"
                | "while"
                | "do"
                | "return"
                | "break"
                | "continue"
                | "discard"
                | "switch"
                | "case"
                | "default"
                | "struct"
                | "const"
                | "uniform"
                | "in"
                | "out"
                | "inout"
                | "attribute"
                | "varying"
                | "true"
                | "false"
                | "highp"
                | "mediump"
                | "lowp"
                | "precision"
                | "invariant"
                | "centroid"
                | "flat"
                | "smooth"
                | "noperspective"
                | "layout"
        )
}

/// Qualifiers a local declaration may start with.
const LOCAL_QUALIFIERS: [&str; 5] = ["const", "highp", "mediump", "lowp", "invariant"];

/// (precedence, right-associative) of a binary operator; `?` stands for the
/// conditional operator.
fn binary_precedence(op: &str) -> Option<(u8, bool)> {
    Some(match op {
        "," => (COMMA, false),
        _ if ASSIGNMENT_OPERATORS.contains(&op) => (ASSIGNMENT, true),
        "?" => (CONDITIONAL, true),
        "||" => (4, false),
        "^^" => (5, false),
        "&&" => (6, false),
        "|" => (7, false),
        "^" => (8, false),
        "&" => (9, false),
        "==" | "!=" => (10, false),
        "<" | ">" | "<=" | ">=" => (11, false),
        "<<" | ">>" => (12, false),
        "+" | "-" => (13, false),
        "*" | "/" | "%" => (14, false),
        _ => return None,
    })
}

pub(super) const COMMA: u8 = 1;
pub(super) const ASSIGNMENT: u8 = 2;
const CONDITIONAL: u8 = 3;

pub(super) struct Parser<'t, 'a> {
    pub(super) t: &'t Tokens<'a>,
    pub(super) i: Tok,
    /// One past the last token to read (a body's `}`, an item's `;`).
    pub(super) end: Tok,
    pub(super) depth: usize,
    pub(super) structs: &'t mut HashSet<&'a str>,
    /// Per open scope, the struct names a variable hides there (`vec4 Name`
    /// after `struct Name`: `Name` is the variable until the scope ends).
    pub(super) hidden: Vec<Vec<&'a str>>,
}

pub(super) type Parsed<T> = Result<T, ParseError>;

impl<'a> Parser<'_, 'a> {
    pub(super) fn s(&self, k: Tok) -> &'a str {
        if k < self.end {
            self.t.s(k)
        } else {
            ""
        }
    }

    pub(super) fn peek(&self) -> &'a str {
        self.s(self.i)
    }

    pub(super) fn error(&self, expected: &'static str) -> ParseError {
        ParseError {
            at: self.i.min(self.end.saturating_sub(1)),
            expected,
        }
    }

    pub(super) fn bump(&mut self) -> Tok {
        self.i += 1;
        self.i - 1
    }

    pub(super) fn eat(&mut self, word: &str) -> Option<Tok> {
        (self.peek() == word && self.i < self.end).then(|| self.bump())
    }

    pub(super) fn expect(&mut self, word: &'static str) -> Parsed<Tok> {
        self.eat(word).ok_or_else(|| self.error(word))
    }

    pub(super) fn is_name(&self, k: Tok) -> bool {
        k < self.end && self.t.is_ident(k) && !is_reserved(self.t.s(k))
    }

    pub(super) fn name(&mut self) -> Parsed<Tok> {
        if self.is_name(self.i) {
            Ok(self.bump())
        } else {
            Err(self.error("a name"))
        }
    }

    pub(super) fn is_type(&self, k: Tok) -> bool {
        let w = self.s(k);
        is_builtin_type(w)
            || (self.structs.contains(w) && !self.hidden.iter().any(|h| h.contains(&w)))
    }

    /// One level deeper; every recursion passes here.
    fn enter(&mut self) -> Parsed<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.error("less deeply nested code"));
        }
        Ok(())
    }

    fn block(&mut self) -> Parsed<(Tok, Vec<Stmt>, Tok)> {
        let open = self.expect("{")?;
        self.hidden.push(Vec::new());
        let mut stmts = Vec::new();
        while self.peek() != "}" {
            if self.i >= self.end {
                return Err(self.error("}"));
            }
            stmts.push(self.statement()?);
        }
        self.hidden.pop();
        Ok((open, stmts, self.bump()))
    }

    fn statement(&mut self) -> Parsed<Stmt> {
        self.enter()?;
        let stmt = self.statement_here()?;
        self.depth -= 1;
        Ok(stmt)
    }

    /// One statement, by its first token. Each kind is a function of its
    /// own, so that a nested statement costs the stack only its own frame.
    fn statement_here(&mut self) -> Parsed<Stmt> {
        match self.peek() {
            "{" => {
                let (open, stmts, close) = self.block()?;
                Ok(Stmt::Block { open, stmts, close })
            }
            ";" => Ok(Stmt::Empty(self.bump())),
            "if" => self.if_statement(),
            "while" => self.while_statement(),
            "do" => self.do_while_statement(),
            "for" => self.for_statement(),
            "switch" => self.switch_statement(),
            "case" | "default" => self.label(),
            "return" | "break" | "continue" | "discard" => self.jump(),
            "precision" => self.precision_statement(),
            _ if self.declaration_starts() => Ok(Stmt::Decl(self.local_decl()?)),
            _ => self.expression_statement(),
        }
    }

    fn expression_statement(&mut self) -> Parsed<Stmt> {
        let expr = self.expr(COMMA)?;
        let semi = self.expect(";")?;
        Ok(Stmt::Expr { expr, semi })
    }

    fn if_statement(&mut self) -> Parsed<Stmt> {
        let kw = self.bump();
        self.expect("(")?;
        let cond = self.expr(COMMA)?;
        self.expect(")")?;
        let then = Box::new(self.statement()?);
        let otherwise = match self.eat("else") {
            Some(_) => Some(Box::new(self.statement()?)),
            None => None,
        };
        Ok(Stmt::If {
            kw,
            cond,
            then,
            otherwise,
        })
    }

    fn while_statement(&mut self) -> Parsed<Stmt> {
        let kw = self.bump();
        self.expect("(")?;
        let cond = self.condition()?;
        self.expect(")")?;
        let body = Box::new(self.statement()?);
        Ok(Stmt::While { kw, cond, body })
    }

    fn do_while_statement(&mut self) -> Parsed<Stmt> {
        let kw = self.bump();
        let body = Box::new(self.statement()?);
        self.expect("while")?;
        self.expect("(")?;
        let cond = self.expr(COMMA)?;
        self.expect(")")?;
        let semi = self.expect(";")?;
        Ok(Stmt::DoWhile {
            kw,
            body,
            cond,
            semi,
        })
    }

    fn for_statement(&mut self) -> Parsed<Stmt> {
        let kw = self.bump();
        self.expect("(")?;
        self.hidden.push(Vec::new());
        let init = Box::new(match self.peek() {
            ";" => Stmt::Empty(self.bump()),
            _ if self.declaration_starts() => Stmt::Decl(self.local_decl()?),
            _ => self.expression_statement()?,
        });
        let cond = match self.peek() {
            ";" => None,
            _ => Some(self.condition()?),
        };
        self.expect(";")?;
        let step = match self.peek() {
            ")" => None,
            _ => Some(self.expr(COMMA)?),
        };
        self.expect(")")?;
        let body = Box::new(self.statement()?);
        self.hidden.pop();
        Ok(Stmt::For {
            kw,
            init,
            cond,
            step,
            body,
        })
    }

    fn switch_statement(&mut self) -> Parsed<Stmt> {
        let kw = self.bump();
        self.expect("(")?;
        let value = self.expr(COMMA)?;
        self.expect(")")?;
        let (open, stmts, close) = self.block()?;
        Ok(Stmt::Switch {
            kw,
            value,
            open,
            stmts,
            close,
        })
    }

    /// `case VALUE:` or `default:`.
    fn label(&mut self) -> Parsed<Stmt> {
        let kw = self.bump();
        let value = match self.s(kw) {
            "case" => Some(self.expr(COMMA)?),
            _ => None,
        };
        self.expect(":")?;
        Ok(Stmt::Label { kw, value })
    }

    /// `return [VALUE];`, `break;`, `continue;`, `discard;`.
    fn jump(&mut self) -> Parsed<Stmt> {
        let kw = self.bump();
        let value = match (self.s(kw), self.peek()) {
            ("return", w) if w != ";" => Some(self.expr(COMMA)?),
            _ => None,
        };
        let semi = self.expect(";")?;
        Ok(Stmt::Jump { kw, value, semi })
    }

    /// `precision highp float;`: a statement that declares nothing.
    fn precision_statement(&mut self) -> Parsed<Stmt> {
        self.bump();
        if !matches!(self.peek(), "highp" | "mediump" | "lowp") {
            return Err(self.error("a precision"));
        }
        self.bump();
        if !self.is_type(self.i) {
            return Err(self.error("a type"));
        }
        self.bump();
        Ok(Stmt::Empty(self.expect(";")?))
    }

    /// Whether a declaration starts here: a qualifier, `struct`, or a type
    /// followed by a name (`vec3 n`, `float[2] a`); a type followed by `(`
    /// is a constructor.
    fn declaration_starts(&self) -> bool {
        let w = self.peek();
        if LOCAL_QUALIFIERS.contains(&w) || w == "struct" {
            return true;
        }
        if !self.is_type(self.i) {
            return false;
        }
        let mut k = self.i + 1;
        if self.s(k) == "[" {
            match self.t.matching_within(k, self.end - k) {
                Some(close) => k = close + 1,
                None => return false,
            }
        }
        self.is_name(k)
    }

    fn local_decl(&mut self) -> Parsed<LocalDecl> {
        let first = self.i;
        while LOCAL_QUALIFIERS.contains(&self.peek()) {
            self.bump();
        }
        let ty = self.type_spec()?;
        let mut declarators = Vec::new();
        if self.peek() != ";" || ty.members.is_empty() {
            loop {
                declarators.push(self.declarator(true)?);
                if self.eat(",").is_none() {
                    break;
                }
            }
        }
        let semi = self.expect(";")?;
        Ok(LocalDecl {
            first,
            ty,
            declarators,
            semi,
        })
    }

    /// A variable's declarator (`with_init`) or a struct member's.
    pub(super) fn declarator(&mut self, with_init: bool) -> Parsed<Declarator> {
        let name = self.name()?;
        let array = self.array()?;
        let init = match with_init.then(|| self.eat("=")).flatten() {
            Some(_) => Some(self.expr(ASSIGNMENT)?),
            None => None,
        };
        if with_init && self.structs.contains(self.t.s(name)) {
            if let Some(scope) = self.hidden.last_mut() {
                scope.push(self.t.s(name));
            }
        }
        Ok(Declarator { name, array, init })
    }

    pub(super) fn type_spec(&mut self) -> Parsed<TypeSpec> {
        if self.peek() == "struct" {
            return self.struct_spec();
        }
        if !self.is_type(self.i) {
            return Err(self.error("a type"));
        }
        let name = self.bump();
        let array = self.array()?;
        Ok(TypeSpec {
            name,
            array,
            members: Vec::new(),
        })
    }

    /// `struct S { members }` defined in a body (S becomes a type name).
    pub(super) fn struct_spec(&mut self) -> Parsed<TypeSpec> {
        let kw = self.bump();
        let name = match self.is_name(self.i) {
            true => {
                let n = self.bump();
                self.structs.insert(self.t.s(n));
                n
            }
            false => kw,
        };
        self.expect("{")?;
        let mut members = Vec::new();
        while self.eat("}").is_none() {
            if self.i >= self.end {
                return Err(self.error("}"));
            }
            while matches!(self.peek(), "highp" | "mediump" | "lowp") {
                self.bump();
            }
            let ty = self.type_spec()?;
            let mut names = vec![self.declarator(false)?];
            while self.eat(",").is_some() {
                names.push(self.declarator(false)?);
            }
            self.expect(";")?;
            members.push((ty, names));
        }
        if members.is_empty() {
            return Err(self.error("a member"));
        }
        Ok(TypeSpec {
            name,
            array: None,
            members,
        })
    }

    pub(super) fn array(&mut self) -> Parsed<Option<Array>> {
        let Some(open) = self.eat("[") else {
            return Ok(None);
        };
        let size = match self.peek() {
            "]" => None,
            _ => Some(Box::new(self.expr(COMMA)?)),
        };
        let close = self.expect("]")?;
        Ok(Some(Array { open, size, close }))
    }

    fn condition(&mut self) -> Parsed<Condition> {
        if self.is_type(self.i) && self.is_name(self.i + 1) {
            let ty = self.type_spec()?;
            let name = self.name()?;
            self.expect("=")?;
            let init = self.expr(ASSIGNMENT)?;
            return Ok(Condition::Decl { ty, name, init });
        }
        Ok(Condition::Expr(self.expr(COMMA)?))
    }

    /// An expression of operators at precedence `min` or tighter.
    pub(super) fn expr(&mut self, min: u8) -> Parsed<Expr> {
        self.enter()?;
        let mut lhs = self.unary()?;
        let mut chain = 0;
        while let Some((precedence, right)) = binary_precedence(self.peek()) {
            if precedence < min {
                break;
            }
            let op = self.bump();
            lhs = if precedence == CONDITIONAL {
                let then = self.expr(COMMA)?;
                self.expect(":")?;
                let otherwise = self.expr(ASSIGNMENT)?;
                Expr::Conditional {
                    cond: Box::new(lhs),
                    then: Box::new(then),
                    otherwise: Box::new(otherwise),
                }
            } else {
                let rhs = self.expr(if right { precedence } else { precedence + 1 })?;
                Expr::Binary {
                    lhs: Box::new(lhs),
                    op,
                    rhs: Box::new(rhs),
                }
            };
            // A left-associative chain deepens the tree without recursing.
            chain += 1;
            if chain > MAX_CHAIN {
                return Err(self.error("a shorter chain of operators"));
            }
        }
        self.depth -= 1;
        Ok(lhs)
    }

    fn unary(&mut self) -> Parsed<Expr> {
        if matches!(self.peek(), "+" | "-" | "!" | "~" | "++" | "--") {
            self.enter()?;
            let op = self.bump();
            let operand = Box::new(self.unary()?);
            self.depth -= 1;
            return Ok(Expr::Prefix { op, operand });
        }
        self.postfix()
    }

    fn postfix(&mut self) -> Parsed<Expr> {
        let mut e = self.primary()?;
        let mut chain = 0;
        loop {
            e = match self.peek() {
                "[" => {
                    self.bump();
                    let index = Box::new(self.expr(COMMA)?);
                    let close = self.expect("]")?;
                    Expr::Index {
                        base: Box::new(e),
                        index,
                        close,
                    }
                }
                "." => {
                    self.bump();
                    if !self.t.is_ident(self.i) || self.i >= self.end {
                        return Err(self.error("a member name"));
                    }
                    let name = self.bump();
                    match self.eat("(") {
                        Some(_) => {
                            let close = self.expect(")")?;
                            Expr::Method {
                                base: Box::new(e),
                                name,
                                close,
                            }
                        }
                        None => Expr::Field {
                            base: Box::new(e),
                            name,
                        },
                    }
                }
                "++" | "--" => Expr::Postfix {
                    operand: Box::new(e),
                    op: self.bump(),
                },
                _ => break,
            };
            chain += 1;
            if chain > MAX_CHAIN {
                return Err(self.error("a shorter chain of operators"));
            }
        }
        Ok(e)
    }

    fn primary(&mut self) -> Parsed<Expr> {
        let k = self.i;
        if k >= self.end {
            return Err(self.error("an expression"));
        }
        if self.t.toks[k].kind == TokenKind::Number || matches!(self.peek(), "true" | "false") {
            return Ok(Expr::Literal(self.bump()));
        }
        if self.peek() == "(" {
            let open = self.bump();
            let inner = Box::new(self.expr(COMMA)?);
            let close = self.expect(")")?;
            return Ok(Expr::Paren { open, inner, close });
        }
        if self.is_type(k) {
            let callee = self.bump();
            let array = self.array()?;
            let (args, close) = self.arguments()?;
            return Ok(Expr::Call {
                callee,
                array,
                args,
                close,
            });
        }
        if self.is_name(k) {
            let name = self.bump();
            if self.peek() == "(" {
                let (args, close) = self.arguments()?;
                return Ok(Expr::Call {
                    callee: name,
                    array: None,
                    args,
                    close,
                });
            }
            return Ok(Expr::Name(name));
        }
        Err(self.error("an expression"))
    }

    /// `(a, b)`, `()` or `(void)`: the arguments and the `)`.
    fn arguments(&mut self) -> Parsed<(Vec<Expr>, Tok)> {
        self.expect("(")?;
        if self.peek() == "void" && self.s(self.i + 1) == ")" {
            self.bump();
        }
        let mut args = Vec::new();
        if let Some(close) = self.eat(")") {
            return Ok((args, close));
        }
        loop {
            args.push(self.expr(ASSIGNMENT)?);
            if self.eat(",").is_none() {
                return Ok((args, self.expect(")")?));
            }
        }
    }
}
