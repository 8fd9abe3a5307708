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
//!
//! Work is bounded: a text has at most [`MAX_LENGTH`] characters and at most
//! [`MAX_DEPTH`] levels of nesting (parentheses, calls and `^` exponents), and
//! sums and products are parsed flat (n-ary), so parsing and evaluation never
//! recurse deeper than a small multiple of [`MAX_DEPTH`].

use thiserror::Error;

/// Longest expression text accepted (characters); a 200,000-term sum fits.
pub const MAX_LENGTH: usize = 1_000_000;

/// Deepest nesting accepted: parentheses, function calls and `^` exponents
/// each open one level. Printed equations need fewer than ten.
pub const MAX_DEPTH: usize = 200;

/// Why an expression could not be parsed or bound.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ExprError {
    /// The text is not a well-formed expression.
    #[error("at character {position} of '{text}': {message}")]
    Syntax {
        /// The text.
        text: String,
        /// The position (byte offset).
        position: usize,
        /// What is wrong.
        message: String,
    },
    /// The text is longer than [`MAX_LENGTH`].
    #[error("an expression of {length} characters ('{start}'); at most {limit} are accepted")]
    TooLong {
        /// The length (characters).
        length: usize,
        /// The text as quoted ([`crate::quote::shown`]).
        start: String,
        /// The limit.
        limit: usize,
    },
    /// The text nests deeper than [`MAX_DEPTH`].
    #[error("at character {position} of '{text}': nested more than {limit} levels deep")]
    TooDeep {
        /// The text.
        text: String,
        /// The position (byte offset).
        position: usize,
        /// The limit.
        limit: usize,
    },
    /// A variable that nothing defines.
    #[error("unknown name '{name}' in '{text}'")]
    UnknownName {
        /// The text.
        text: String,
        /// The name.
        name: String,
    },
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
    /// t₀ ± t₁ ± …, evaluated left to right; `true` marks a subtracted term
    /// (the first term is never subtracted).
    Sum(Vec<(bool, Expr)>),
    /// f₀ ×/÷ f₁ ×/÷ …, evaluated left to right; `true` marks a divisor
    /// (the first factor is never one).
    Product(Vec<(bool, Expr)>),
    /// x^y.
    Power(Box<Expr>, Box<Expr>),
    /// f(x) or f(x, y).
    Call(Func, Vec<Expr>),
}

impl Expr {
    /// Parses `text`, resolving each name to a slot with `slot_of`.
    pub fn parse(text: &str, slot_of: &dyn Fn(&str) -> Option<usize>) -> Result<Expr, ExprError> {
        let length = text.chars().count();
        if length > MAX_LENGTH {
            return Err(ExprError::TooLong {
                length,
                start: crate::quote::shown(text),
                limit: MAX_LENGTH,
            });
        }
        let mut p = Parser {
            text,
            chars: text.char_indices().collect(),
            at: 0,
            depth: 0,
            slot_of,
        };
        let e = p.sum()?;
        p.skip_space();
        if p.at < p.chars.len() {
            return Err(p.error("unexpected text after the expression"));
        }
        Ok(e)
    }

    /// The expression compiled into a [`Program`] (recursing as deep as the
    /// nesting, which [`Expr::parse`] bounds by [`MAX_DEPTH`]).
    pub fn compile(&self) -> Program {
        let mut p = Program::default();
        self.emit(&mut p.ops);
        p
    }

    fn emit(&self, ops: &mut Vec<Op>) {
        let chain = |ops: &mut Vec<Op>, parts: &[(bool, Expr)], empty: f64, op: [Binary; 2]| {
            let Some(((_, first), rest)) = parts.split_first() else {
                ops.push(Op::Number(empty));
                return;
            };
            first.emit(ops);
            for (inverse, part) in rest {
                part.emit(ops);
                push_binary(ops, op[usize::from(*inverse)]);
            }
        };
        match self {
            Expr::Number(v) => ops.push(Op::Number(*v)),
            Expr::Slot(i) => ops.push(Op::Slot(*i)),
            Expr::Neg(x) => {
                x.emit(ops);
                ops.push(Op::Neg);
            }
            Expr::Sum(terms) => chain(ops, terms, 0.0, [Binary::Add, Binary::Sub]),
            Expr::Product(factors) => chain(ops, factors, 1.0, [Binary::Mul, Binary::Div]),
            Expr::Power(a, b) => {
                a.emit(ops);
                b.emit(ops);
                push_binary(ops, Binary::Pow);
            }
            Expr::Call(f, args) => {
                for a in args {
                    a.emit(ops);
                }
                ops.push(Op::Call(*f));
            }
        }
    }

    /// Evaluates with the slot values in `table`. The recursion is as deep as
    /// the nesting, which [`Expr::parse`] bounds by [`MAX_DEPTH`].
    pub fn eval(&self, table: &[f64]) -> f64 {
        match self {
            Expr::Number(v) => *v,
            Expr::Slot(i) => table[*i],
            Expr::Neg(x) => -x.eval(table),
            Expr::Sum(terms) => {
                let mut terms = terms.iter();
                let first = terms.next().map_or(0.0, |(_, t)| t.eval(table));
                terms.fold(first, |acc, (minus, t)| {
                    let v = t.eval(table);
                    if *minus { acc - v } else { acc + v }
                })
            }
            Expr::Product(factors) => {
                let mut factors = factors.iter();
                let first = factors.next().map_or(1.0, |(_, f)| f.eval(table));
                factors.fold(first, |acc, (divide, f)| {
                    let v = f.eval(table);
                    if *divide { acc / v } else { acc * v }
                })
            }
            Expr::Power(a, b) => power(a.eval(table), b.eval(table)),
            Expr::Call(f, args) => {
                let x = args[0].eval(table);
                let y = args.get(1).map_or(0.0, |a| a.eval(table));
                f.apply(x, y)
            }
        }
    }
}

/// a^b, by repeated multiplication for a small integer exponent (the
/// squares and cubes of derived terms), else by `powf`.
fn power(a: f64, b: f64) -> f64 {
    if b.fract() == 0.0 && b.abs() <= 16.0 {
        a.powi(b as i32)
    } else {
        a.powf(b)
    }
}

/// A binary operation.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Binary {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl Binary {
    fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Binary::Add => a + b,
            Binary::Sub => a - b,
            Binary::Mul => a * b,
            Binary::Div => a / b,
            Binary::Pow => power(a, b),
        }
    }
}

/// The right operand of a fused step: a number or a slot's value.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Operand {
    Number(f64),
    Slot(usize),
}

/// One step of a [`Program`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    /// Push a number.
    Number(f64),
    /// Push the value of a slot.
    Slot(usize),
    /// Negate the top.
    Neg,
    /// Pop b, pop a, push a ∘ b.
    Binary(Binary),
    /// Replace the top a by a ∘ operand: a push of the operand and `Binary` in one step.
    With(Binary, Operand),
    /// Pop the arguments (the last on top), push f of them.
    Call(Func),
}

/// Appends a binary step, fused with the push of its right operand when
/// that push is the last step (the same operation on the same values).
fn push_binary(ops: &mut Vec<Op>, op: Binary) {
    let operand = match ops.last() {
        Some(Op::Number(v)) => Some(Operand::Number(*v)),
        Some(Op::Slot(i)) => Some(Operand::Slot(*i)),
        _ => None,
    };
    // The fused step needs its left operand below: a program of one push has none.
    match operand {
        Some(b) if ops.len() >= 2 => {
            ops.pop();
            ops.push(Op::With(op, b));
        }
        _ => ops.push(Op::Binary(op)),
    }
}

/// An expression compiled once into postfix steps over a value stack, for
/// evaluation at many states without walking the tree; its results are
/// those of [`Expr::eval`], operation for operation. The top of the stack
/// is held apart (in a register), and a push followed by a binary
/// operation is one step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Program {
    ops: Vec<Op>,
}

impl Program {
    /// The value with the slot values in `table`; `stack` is scratch, reused between calls.
    pub fn eval(&self, table: &[f64], stack: &mut Vec<f64>) -> f64 {
        stack.clear();
        // The top of the stack; below it, `stack` (whose first entry is this
        // placeholder once anything is pushed, never read by a well-formed program).
        let mut top = f64::NAN;
        for op in &self.ops {
            match *op {
                Op::Number(v) => {
                    stack.push(top);
                    top = v;
                }
                Op::Slot(i) => {
                    stack.push(top);
                    top = table[i];
                }
                Op::Neg => top = -top,
                Op::Binary(b) => {
                    let a = stack.pop().unwrap_or(f64::NAN);
                    top = b.apply(a, top);
                }
                Op::With(b, Operand::Number(v)) => top = b.apply(top, v),
                Op::With(b, Operand::Slot(i)) => top = b.apply(top, table[i]),
                Op::Call(f) => {
                    let y = if f.arity() == 2 {
                        let y = top;
                        top = stack.pop().unwrap_or(f64::NAN);
                        y
                    } else {
                        0.0
                    };
                    top = f.apply(top, y);
                }
            }
        }
        top
    }
}

struct Parser<'a> {
    text: &'a str,
    chars: Vec<(usize, char)>,
    at: usize,
    /// Levels of nesting open at `at`.
    depth: usize,
    slot_of: &'a dyn Fn(&str) -> Option<usize>,
}

impl Parser<'_> {
    fn error(&self, message: &str) -> ExprError {
        ExprError::Syntax {
            text: crate::quote::shown(self.text),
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

    /// Opens one level of nesting, refusing more than [`MAX_DEPTH`].
    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(ExprError::TooDeep {
                text: crate::quote::shown(self.text),
                position: self.at + 1,
                limit: MAX_DEPTH,
            });
        }
        Ok(())
    }

    /// `inner` one level deeper.
    fn nested<T>(
        &mut self,
        inner: impl FnOnce(&mut Self) -> Result<T, ExprError>,
    ) -> Result<T, ExprError> {
        self.enter()?;
        let result = inner(self);
        self.depth -= 1;
        result
    }

    /// sum := product (('+' | '-') product)*, kept flat.
    fn sum(&mut self) -> Result<Expr, ExprError> {
        let mut terms = vec![(false, self.product()?)];
        while let Some(op @ ('+' | '-')) = self.peek() {
            self.at += 1;
            terms.push((op == '-', self.product()?));
        }
        Ok(flat(terms, Expr::Sum))
    }

    /// product := unary (('*' | '/') unary)*, kept flat.
    fn product(&mut self) -> Result<Expr, ExprError> {
        let mut factors = vec![(false, self.unary()?)];
        while let Some(op @ ('*' | '/')) = self.peek() {
            self.at += 1;
            factors.push((op == '/', self.unary()?));
        }
        Ok(flat(factors, Expr::Product))
    }

    /// unary := ('-' | '+')* power; the signs are counted, not nested.
    fn unary(&mut self) -> Result<Expr, ExprError> {
        let mut negative = false;
        loop {
            if self.eat('-') {
                negative = !negative;
            } else if !self.eat('+') {
                break;
            }
        }
        let e = self.power()?;
        Ok(if negative { Expr::Neg(Box::new(e)) } else { e })
    }

    /// power := atom ('^' unary)?   (right-associative; the exponent may be signed)
    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.eat('^') {
            let exponent = self.nested(Self::unary)?;
            return Ok(Expr::Power(Box::new(base), Box::new(exponent)));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr, ExprError> {
        match self.peek() {
            Some('(') => {
                self.at += 1;
                let e = self.nested(Self::sum)?;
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
        // `start` may be the end of the text ("1e" at the end: no exponent digits).
        let byte = |i: usize| self.chars.get(i).map_or(self.text.len(), |c| c.0);
        let from = byte(start);
        let to = byte(self.at);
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
            self.error(&format!(
                "'{}' is not a number",
                crate::quote::Shown(&digits)
            ))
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
            let args = self.nested(|p| {
                let mut args = vec![p.sum()?];
                while p.eat(',') {
                    args.push(p.sum()?);
                }
                Ok(args)
            })?;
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
                    text: crate::quote::shown(self.text),
                    name: crate::quote::shown(&name),
                })
            }
        }
    }
}

/// One term alone, or the n-ary node of several.
fn flat(mut parts: Vec<(bool, Expr)>, node: fn(Vec<(bool, Expr)>) -> Expr) -> Expr {
    if parts.len() == 1
        && let Some((_, only)) = parts.pop()
    {
        return only;
    }
    node(parts)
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
    fn the_compiled_program_gives_the_tree_s_values() {
        let names = ["a", "b", "q2"];
        let table = [3.0, 2.0, 0.5];
        let mut stack = Vec::new();
        for text in [
            "-a^2",
            "2^3^2",
            "a - b - 1",
            "12/b/3",
            "-a*-b",
            "atan2(b, -a)",
            "sin(2*(q2 + a)) - 1/3*a*b^2*cos(q2)/7 + exp(-q2)",
        ] {
            let e = Expr::parse(text, &|n| names.iter().position(|m| *m == n)).unwrap();
            assert_eq!(
                e.compile().eval(&table, &mut stack).to_bits(),
                e.eval(&table).to_bits(),
                "{text}"
            );
        }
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
