//! The integer expression of `#if` and `#elif`, after `defined` and macro
//! expansion: integer literals (decimal, octal, hexadecimal), parentheses and
//! the operators of GLSL's preprocessor, with C's precedence. A name left
//! after expansion reads 0, as in C and in Mesa's desktop GLSL. Refuses, with
//! a message: anything else (floats, `?:`, assignments), unbalanced
//! parentheses, division by zero.

use super::lexer::PpKind;

/// One token of the expression: its kind and text.
pub type ExprToken<'a> = (PpKind, &'a str);

pub fn evaluate(tokens: &[ExprToken]) -> Result<i64, String> {
    if tokens.is_empty() {
        return Err("the condition is empty".into());
    }
    let mut p = Parser {
        tokens,
        at: 0,
        depth: 0,
    };
    let v = p.binary(0)?;
    match p.tokens.get(p.at) {
        None => Ok(v),
        Some((_, t)) => Err(format!("unexpected `{t}` in the condition")),
    }
}

struct Parser<'t, 'a> {
    tokens: &'t [ExprToken<'a>],
    at: usize,
    /// Unary operators and parentheses open at once.
    depth: usize,
}

/// Binary operators by precedence, lowest first.
const LEVELS: [&[&str]; 10] = [
    &["||"],
    &["&&"],
    &["|"],
    &["^"],
    &["&"],
    &["==", "!="],
    &["<", ">", "<=", ">="],
    &["<<", ">>"],
    &["+", "-"],
    &["*", "/", "%"],
];

/// Deeper than this, a condition is refused rather than risk the stack.
const MAX_DEPTH: usize = 128;

impl Parser<'_, '_> {
    fn peek(&self) -> Option<&str> {
        self.tokens.get(self.at).map(|t| t.1)
    }

    fn binary(&mut self, level: usize) -> Result<i64, String> {
        if level == LEVELS.len() {
            return self.unary();
        }
        let mut lhs = self.binary(level + 1)?;
        while let Some(op) = self.peek().filter(|op| LEVELS[level].contains(op)) {
            let op = op.to_string();
            self.at += 1;
            let rhs = self.binary(level + 1)?;
            lhs = apply(&op, lhs, rhs)?;
        }
        Ok(lhs)
    }

    fn unary(&mut self) -> Result<i64, String> {
        if self.depth > MAX_DEPTH {
            return Err("the condition is nested too deeply".into());
        }
        let Some(&(kind, text)) = self.tokens.get(self.at) else {
            return Err("the condition ends where a value is expected".into());
        };
        self.at += 1;
        self.depth += 1;
        let value = match (kind, text) {
            (PpKind::Punct, "+") => self.unary(),
            (PpKind::Punct, "-") => self.unary().map(i64::wrapping_neg),
            (PpKind::Punct, "~") => self.unary().map(|v| !v),
            (PpKind::Punct, "!") => self.unary().map(|v| (v == 0) as i64),
            (PpKind::Punct, "(") => self.binary(0).and_then(|v| match self.peek() {
                Some(")") => {
                    self.at += 1;
                    Ok(v)
                }
                _ => Err("`(` without its `)` in the condition".into()),
            }),
            (PpKind::Number, n) => integer(n),
            // A name no macro defines.
            (PpKind::Ident, _) => Ok(0),
            (_, t) => Err(format!("unexpected `{t}` in the condition")),
        };
        self.depth -= 1;
        value
    }
}

fn apply(op: &str, a: i64, b: i64) -> Result<i64, String> {
    Ok(match op {
        "||" => (a != 0 || b != 0) as i64,
        "&&" => (a != 0 && b != 0) as i64,
        "|" => a | b,
        "^" => a ^ b,
        "&" => a & b,
        "==" => (a == b) as i64,
        "!=" => (a != b) as i64,
        "<" => (a < b) as i64,
        ">" => (a > b) as i64,
        "<=" => (a <= b) as i64,
        ">=" => (a >= b) as i64,
        "<<" => a.wrapping_shl(b as u32),
        ">>" => a.wrapping_shr(b as u32),
        "+" => a.wrapping_add(b),
        "-" => a.wrapping_sub(b),
        "*" => a.wrapping_mul(b),
        "/" | "%" if b == 0 => return Err("division by zero in the condition".into()),
        "/" => a.wrapping_div(b),
        _ => a.wrapping_rem(b),
    })
}

/// An integer literal: `12`, `012` (octal), `0x1F`, with an optional `u`.
fn integer(text: &str) -> Result<i64, String> {
    let digits = text.trim_end_matches(['u', 'U']);
    let parsed = if let Some(hex) = digits.strip_prefix("0x").or(digits.strip_prefix("0X")) {
        u64::from_str_radix(hex, 16)
    } else if digits.len() > 1 && digits.starts_with('0') {
        u64::from_str_radix(&digits[1..], 8)
    } else {
        digits.parse::<u64>()
    };
    parsed
        .map(|v| v as i64)
        .map_err(|_| format!("`{text}` is not an integer; a condition takes integers only"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::preprocess::lexer::lex;

    fn eval(src: &str) -> Result<i64, String> {
        let lexed = lex(src);
        let toks: Vec<ExprToken> = lexed
            .tokens
            .iter()
            .map(|t| (t.kind, &src[t.span.clone()]))
            .collect();
        evaluate(&toks)
    }

    #[test]
    fn precedence_is_cs() {
        assert_eq!(eval("1 + 2 * 3"), Ok(7));
        assert_eq!(eval("(1 + 2) * 3"), Ok(9));
        assert_eq!(eval("1 << 2 + 1"), Ok(8));
        assert_eq!(eval("1 || 0 && 0"), Ok(1));
        assert_eq!(eval("-2 < 1 == 1"), Ok(1));
        assert_eq!(eval("!0 + ~0"), Ok(0));
        assert_eq!(eval("0x10 | 010"), Ok(24));
        assert_eq!(eval("7 % 4 ^ 1"), Ok(2));
    }

    #[test]
    fn an_unknown_name_is_zero() {
        assert_eq!(eval("FOO + 1"), Ok(1));
    }

    #[test]
    fn malformed_conditions_are_refused() {
        assert!(eval("1 / 0").is_err());
        assert!(eval("(1").is_err());
        assert!(eval("1 ? 2 : 3").is_err());
        assert!(eval("1.5").is_err());
        assert!(eval("").is_err());
        assert!(eval(&"(".repeat(10_000)).is_err());
    }
}
