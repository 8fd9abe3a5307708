//! Arithmetic expressions over named variables, as users write derived terms:
//! `1/2*m1*a1^2 - m3*a2*a3*sin(2*q2 + q3)*qd1*qd2`.
//!
//! Precedence is the mathematical one: `^` binds tighter than unary minus and
//! is right-associative (`-a^2` is −(a²), `2^3^2` is 2⁹), then `*` `/`, then
//! `+` `-`, all left-associative. Our own parser because the crates at hand
//! bind unary minus tighter than `^`, which silently flips the sign of a term
//! such as `-a2^2*m3`.
//!
//! Functions: sin cos tan asin acos atan sqrt exp ln abs, and atan2(y, x).
//! Constants: `pi` (also `PI`, `π`).

use thiserror::Error;

/// Why an expression could not be parsed or bound.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ExprError {
    /// The text is not a well-formed expression.
    #[error("at character {position} of '{text}': {message}")]
    Syntax {
        text: String,
        position: usize,
        message: String,
    },
    /// A variable that nothing defines.
    #[error("unknown name '{name}' in '{text}'")]
    UnknownName { text: String, name: String },
}

/// A function an expression may call.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(missing_docs)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Exp,
    Ln,
    Abs,
    Atan2,
}

impl Func {
    fn named(name: &str) -> Option<Func> {
        Some(match name {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "asin" => Func::Asin,
            "acos" => Func::Acos,
            "atan" => Func::Atan,
            "sqrt" => Func::Sqrt,
            "exp" => Func::Exp,
            "ln" => Func::Ln,
            "abs" => Func::Abs,
            "atan2" => Func::Atan2,
            _ => return None,
        })
    }

    fn arity(self) -> usize {
        if self == Func::Atan2 { 2 } else { 1 }
    }

    fn apply(self, x: f64, y: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Abs => x.abs(),
            Func::Atan2 => x.atan2(y),
        }
    }
}

/// A parsed expression whose variables are slots of a value table.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Number(f64),
    /// The value in slot `n` of the table.
    Slot(usize),
    /// −x.
    Neg(Box<Expr>),
    /// x op y.
    Binary(char, Box<Expr>, Box<Expr>),
    /// f(x) or f(x, y).
    Call(Func, Vec<Expr>),
}

impl Expr {
    /// Parses `text`, resolving each name to a slot with `slot_of`.
    pub fn parse(text: &str, slot_of: &dyn Fn(&str) -> Option<usize>) -> Result<Expr, ExprError> {
        let mut p = Parser {
            text,
            chars: text.char_indices().collect(),
            at: 0,
            slot_of,
        };
        let e = p.sum()?;
        p.skip_space();
        if p.at < p.chars.len() {
            return Err(p.error("unexpected text after the expression"));
        }
        Ok(e)
    }

    /// Evaluates with the slot values in `table`.
    pub fn eval(&self, table: &[f64]) -> f64 {
        match self {
            Expr::Number(v) => *v,
            Expr::Slot(i) => table[*i],
            Expr::Neg(x) => -x.eval(table),
            Expr::Binary(op, a, b) => {
                let (a, b) = (a.eval(table), b.eval(table));
                match op {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    _ => a.powf(b),
                }
            }
            Expr::Call(f, args) => {
                let x = args[0].eval(table);
                let y = args.get(1).map_or(0.0, |a| a.eval(table));
                f.apply(x, y)
            }
        }
    }
}

struct Parser<'a> {
    text: &'a str,
    chars: Vec<(usize, char)>,
    at: usize,
    slot_of: &'a dyn Fn(&str) -> Option<usize>,
}

impl Parser<'_> {
    fn error(&self, message: &str) -> ExprError {
        ExprError::Syntax {
            text: self.text.to_string(),
            position: self.at + 1,
            message: message.to_string(),
        }
    }

    fn skip_space(&mut self) {
        while self.at < self.chars.len() && self.chars[self.at].1.is_whitespace() {
            self.at += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.chars.get(self.at).map(|c| c.1)
    }

    fn eat(&mut self, c: char) -> bool {
        let found = self.peek() == Some(c);
        if found {
            self.at += 1;
        }
        found
    }

    /// sum := product (('+' | '-') product)*
    fn sum(&mut self) -> Result<Expr, ExprError> {
        let mut left = self.product()?;
        while let Some(op @ ('+' | '-')) = self.peek() {
            self.at += 1;
            left = Expr::Binary(op, Box::new(left), Box::new(self.product()?));
        }
        Ok(left)
    }

    /// product := unary (('*' | '/') unary)*
    fn product(&mut self) -> Result<Expr, ExprError> {
        let mut left = self.unary()?;
        while let Some(op @ ('*' | '/')) = self.peek() {
            self.at += 1;
            left = Expr::Binary(op, Box::new(left), Box::new(self.unary()?));
        }
        Ok(left)
    }

    /// unary := ('-' | '+') unary | power
    fn unary(&mut self) -> Result<Expr, ExprError> {
        if self.eat('-') {
            return Ok(Expr::Neg(Box::new(self.unary()?)));
        }
        if self.eat('+') {
            return self.unary();
        }
        self.power()
    }

    /// power := atom ('^' unary)?   (right-associative; the exponent may be signed)
    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.eat('^') {
            return Ok(Expr::Binary('^', Box::new(base), Box::new(self.unary()?)));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr, ExprError> {
        match self.peek() {
            Some('(') => {
                self.at += 1;
                let e = self.sum()?;
                if !self.eat(')') {
                    return Err(self.error("expected ')'"));
                }
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => self.name(),
            Some(c) => Err(self.error(&format!("unexpected '{c}'"))),
            None => Err(self.error("the expression ends too early")),
        }
    }

    fn take_while(&mut self, ok: impl Fn(char) -> bool) -> &str {
        let start = self.at;
        while self.at < self.chars.len() && ok(self.chars[self.at].1) {
            self.at += 1;
        }
        let from = self.chars[start].0;
        let to = self.chars.get(self.at).map_or(self.text.len(), |c| c.0);
        &self.text[from..to]
    }

    fn number(&mut self) -> Result<Expr, ExprError> {
        let start = self.at;
        let mut digits = self
            .take_while(|c| c.is_ascii_digit() || c == '.')
            .to_string();
        // An exponent: 1e-9, 2.5E3.
        if matches!(self.chars.get(self.at), Some((_, 'e' | 'E'))) {
            let save = self.at;
            self.at += 1;
            let sign = match self.chars.get(self.at) {
                Some((_, s @ ('+' | '-'))) => {
                    self.at += 1;
                    s.to_string()
                }
                _ => String::new(),
            };
            let exp = self.take_while(|c| c.is_ascii_digit()).to_string();
            if exp.is_empty() {
                self.at = save;
            } else {
                digits = format!("{digits}e{sign}{exp}");
            }
        }
        digits.parse().map(Expr::Number).map_err(|_| {
            self.at = start;
            self.error(&format!("'{digits}' is not a number"))
        })
    }

    fn name(&mut self) -> Result<Expr, ExprError> {
        let start = self.at;
        let name = self
            .take_while(|c| c.is_alphanumeric() || c == '_')
            .to_string();
        if let Some(f) = Func::named(&name) {
            if !self.eat('(') {
                return Err(self.error(&format!("'{name}' needs '(' and its argument")));
            }
            let mut args = vec![self.sum()?];
            while self.eat(',') {
                args.push(self.sum()?);
            }
            if !self.eat(')') {
                return Err(self.error("expected ')'"));
            }
            if args.len() != f.arity() {
                return Err(self.error(&format!(
                    "'{name}' takes {} argument(s), not {}",
                    f.arity(),
                    args.len()
                )));
            }
            return Ok(Expr::Call(f, args));
        }
        if matches!(name.as_str(), "pi" | "PI" | "π") {
            return Ok(Expr::Number(std::f64::consts::PI));
        }
        match (self.slot_of)(&name) {
            Some(slot) => Ok(Expr::Slot(slot)),
            None => {
                self.at = start;
                Err(ExprError::UnknownName {
                    text: self.text.to_string(),
                    name,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(text: &str) -> f64 {
        let names = ["a", "b", "q2"];
        let e = Expr::parse(text, &|n| names.iter().position(|m| *m == n)).unwrap();
        e.eval(&[3.0, 2.0, 0.5])
    }

    #[test]
    fn precedence_is_the_mathematical_one() {
        assert_eq!(eval("-a^2"), -9.0);
        assert_eq!(eval("2^3^2"), 512.0);
        assert_eq!(eval("a - b - 1"), 0.0);
        assert_eq!(eval("12/b/3"), 2.0);
        assert_eq!(eval("1/2*a"), 1.5);
        assert_eq!(eval("a*b^-1"), 1.5);
        assert_eq!(eval("-a*-b"), 6.0);
        assert_eq!(eval("2.5e-1*4 + 1E1"), 11.0);
        assert_eq!(eval("atan2(b, -a)"), 2.0f64.atan2(-3.0));
        assert_eq!(eval("sin(2*(q2 + a))"), (2.0f64 * 3.5).sin());
        assert_eq!(eval("pi"), std::f64::consts::PI);
    }

    #[test]
    fn errors_point_at_the_culprit() {
        let none = |_: &str| None;
        assert!(
            matches!(Expr::parse("m9 + 1", &none), Err(ExprError::UnknownName { name, .. }) if name == "m9")
        );
        assert!(matches!(
            Expr::parse("(1 + 2", &none),
            Err(ExprError::Syntax { .. })
        ));
        assert!(matches!(
            Expr::parse("1 + * 2", &none),
            Err(ExprError::Syntax { position: 5, .. })
        ));
        assert!(matches!(
            Expr::parse("atan2(1)", &none),
            Err(ExprError::Syntax { .. })
        ));
        assert!(matches!(
            Expr::parse("cos 2", &none),
            Err(ExprError::Syntax { .. })
        ));
    }
}
