//! The ASP reasoner, as the Python class `Reasoner`, and `AspError`.
//!
//! Two ways to answer a query, with the same answers:
//! - the *fast path*: every fact is a tuple `(name, *args)` of a predicate declared in
//!   `inputs`, with int or plain-constant arguments; the facts go in as symbol ids
//!   (`Reasoner::add_fact`) and the program compiled once answers;
//! - otherwise the facts are written as text, appended to the program as a second source named
//!   `<facts>`, and that program is checked, compiled and solved (clingo's behaviour for any
//!   facts, at the cost of a compile per query).

use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyInt, PyString, PyTuple};
use srdqn_asp::{Outcome, PredId, Program, Sym, SymbolRef};

create_exception!(
    _srdqn,
    AspError,
    PyValueError,
    "A program the reasoner rejects (syntax, safety, unsupported construct). Attributes: \
     ``file``, ``line``, ``col``, ``message`` of the first error, and ``diagnostics``, every \
     error as ``(file, line, col, message)``."
);

/// The Python exception for a rejected program, with the first error's position as attributes.
pub(crate) fn asp_error(py: Python<'_>, e: &srdqn_asp::Error) -> PyErr {
    let err = AspError::new_err(e.to_string());
    let value = err.value(py);
    let first = e.first();
    let diagnostics: Vec<(String, u32, u32, String)> = e
        .diagnostics
        .iter()
        .map(|d| (d.file.clone(), d.line, d.col, d.message.clone()))
        .collect();
    // Setting attributes on a fresh exception instance cannot fail in practice; if it did, the
    // exception would still carry the full message.
    let _ = value.setattr("file", first.map(|d| d.file.clone()));
    let _ = value.setattr("line", first.map(|d| d.line));
    let _ = value.setattr("col", first.map(|d| d.col));
    let _ = value.setattr("message", first.map(|d| d.message.clone()));
    let _ = value.setattr("diagnostics", diagnostics);
    err
}

/// One argument of a fact given as a tuple.
pub(crate) enum Arg {
    Int(i32),
    /// Term text, as clingo would read it (`key_blue`, `f(1)`, `"quoted"`).
    Text(String),
}

/// One fact from Python.
pub(crate) enum Fact {
    Tuple(String, Vec<Arg>),
    /// Atom text such as `samecolor(key_blue,door_blue)` (a trailing `.` optional).
    Text(String),
}

/// `_*[a-z][A-Za-z0-9_']*`, not `not`: a plain constant clingo reads as itself.
pub(crate) fn is_constant(s: &str) -> bool {
    let rest = s.trim_start_matches('_');
    let mut chars = rest.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '\'')
        && s != "not"
}

fn extract_fact(item: &Bound<'_, PyAny>) -> PyResult<Fact> {
    if let Ok(s) = item.cast::<PyString>() {
        return Ok(Fact::Text(s.to_cow()?.into_owned()));
    }
    let Ok(t) = item.cast::<PyTuple>() else {
        return Err(PyTypeError::new_err(format!(
            "a fact is a str such as \"p(a,1)\" or a tuple such as (\"p\", \"a\", 1), not {}",
            item.get_type().name()?
        )));
    };
    let Some(name) = t.iter().next() else {
        return Err(PyValueError::new_err("an empty tuple is not a fact"));
    };
    let name: String = name
        .extract()
        .map_err(|_| PyTypeError::new_err("a fact tuple starts with the predicate name (a str)"))?;
    if !is_constant(&name) {
        return Err(PyValueError::new_err(format!(
            "{name:?} is not a predicate name (lowercase identifier)"
        )));
    }
    let mut args = Vec::with_capacity(t.len() - 1);
    for a in t.iter().skip(1) {
        if a.is_instance_of::<pyo3::types::PyBool>() {
            return Err(PyTypeError::new_err(
                "a fact argument is an int or a str, not a bool",
            ));
        }
        if a.is_instance_of::<PyInt>() {
            let v: i64 = a.extract()?;
            let v = i32::try_from(v).map_err(|_| {
                PyValueError::new_err(format!(
                    "{v} does not fit clingo's 32-bit integers (fact {name})"
                ))
            })?;
            args.push(Arg::Int(v));
        } else if let Ok(s) = a.cast::<PyString>() {
            args.push(Arg::Text(s.to_cow()?.into_owned()));
        } else {
            return Err(PyTypeError::new_err(format!(
                "a fact argument is an int or a str, not {}",
                a.get_type().name()?
            )));
        }
    }
    Ok(Fact::Tuple(name, args))
}

/// Facts given as an iterable of atoms (each a str or a tuple), not as one str of ASP text.
pub(crate) fn extract_facts_list(facts: &Bound<'_, PyAny>) -> PyResult<Vec<Fact>> {
    match extract_facts(facts)? {
        Ok(facts) => Ok(facts),
        Err(_) => Err(PyTypeError::new_err(
            "facts: an iterable of atoms (\"key(key_red)\" or (\"key\", \"key_red\")), not one str",
        )),
    }
}

fn extract_facts(facts: &Bound<'_, PyAny>) -> PyResult<Result<Vec<Fact>, String>> {
    if let Ok(s) = facts.cast::<PyString>() {
        return Ok(Err(s.to_cow()?.into_owned()));
    }
    let mut out = Vec::new();
    for item in facts.try_iter()? {
        out.push(extract_fact(&item?)?);
    }
    Ok(Ok(out))
}

fn facts_text(facts: &[Fact]) -> String {
    let mut text = String::new();
    for f in facts {
        match f {
            Fact::Text(t) => {
                let t = t.trim();
                text.push_str(t.strip_suffix('.').unwrap_or(t));
            }
            Fact::Tuple(name, args) => {
                text.push_str(name);
                if !args.is_empty() {
                    text.push('(');
                    for (i, a) in args.iter().enumerate() {
                        if i > 0 {
                            text.push(',');
                        }
                        match a {
                            Arg::Int(v) => text.push_str(&v.to_string()),
                            Arg::Text(t) => text.push_str(t),
                        }
                    }
                    text.push(')');
                }
            }
        }
        text.push_str(".\n");
    }
    text
}

/// A value of an answer tuple: an int for numbers, clingo's text for anything else.
enum Value {
    Int(i32),
    Text(String),
}

impl<'py> IntoPyObject<'py> for Value {
    type Target = PyAny;
    type Output = Bound<'py, PyAny>;
    type Error = std::convert::Infallible;

    fn into_pyobject(self, py: Python<'py>) -> Result<Self::Output, Self::Error> {
        Ok(match self {
            Value::Int(v) => v.into_pyobject(py)?.into_any(),
            Value::Text(t) => t.into_pyobject(py)?.into_any(),
        })
    }
}

/// One atom of an answer: its clingo-style text, its predicate name, its arguments.
type Atom = (String, String, Vec<Value>);

/// The shown atoms of a solved reasoner, sorted as clingo-style strings, with their tuples.
fn answer(r: &srdqn_asp::Reasoner) -> Vec<Atom> {
    let mut out: Vec<Atom> = r
        .predicates()
        .filter(|&p| r.is_shown(p))
        .flat_map(|p| {
            let name = r.signature(p).0.to_string();
            r.atoms(p).map(move |a| {
                let args = a
                    .iter()
                    .map(|&s| match r.symbols().get(s) {
                        SymbolRef::Int(v) => Value::Int(v),
                        _ => Value::Text(r.symbols().display(s).to_string()),
                    })
                    .collect();
                (r.display_atom(p, a).to_string(), name.clone(), args)
            })
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// A program of rules in clingo's syntax (stratified normal programs), compiled once.
///
/// ``inputs`` lists the predicates ``(name, arity)`` whose facts queries give; facts of those,
/// given as tuples, take the fast path (no recompilation). Any other facts are appended to the
/// program as text and the whole is compiled for that query, with the same answers.
#[pyclass(module = "srdqn._srdqn")]
pub struct Reasoner {
    source: String,
    filename: String,
    inputs: Vec<(String, usize)>,
    compiled: srdqn_asp::Reasoner,
}

impl Reasoner {
    /// Puts tuple facts of declared inputs in as symbol ids; `false` (nothing changed that
    /// matters: inputs are cleared before each query) if some fact cannot take this path.
    fn add_fast(&mut self, facts: &[Fact]) -> bool {
        let r = &mut self.compiled;
        r.clear_inputs();
        let mut syms: Vec<Sym> = Vec::new();
        for f in facts {
            let Fact::Tuple(name, args) = f else {
                return false;
            };
            let Some(pred) = r.predicate(name, args.len()) else {
                return false;
            };
            if !self
                .inputs
                .iter()
                .any(|(n, a)| n == name && *a == args.len())
            {
                return false;
            }
            syms.clear();
            for a in args {
                match a {
                    Arg::Int(v) => syms.push(r.symbols_mut().int(*v)),
                    Arg::Text(t) if is_constant(t) => syms.push(r.constant(t)),
                    Arg::Text(_) => return false,
                }
            }
            if r.add_fact(pred, &syms).is_err() {
                return false;
            }
        }
        true
    }

    fn run(&mut self, py: Python<'_>, facts: &Bound<'_, PyAny>) -> PyResult<Option<Vec<Atom>>> {
        let facts = extract_facts(facts)?;
        if let Ok(facts) = &facts
            && self.add_fast(facts)
        {
            return Ok(match self.compiled.solve() {
                Outcome::Satisfiable => Some(answer(&self.compiled)),
                Outcome::Unsatisfiable => None,
            });
        }
        let text = match facts {
            Ok(facts) => facts_text(&facts),
            Err(text) => text,
        };
        let mut r = Program::parse(&[(&self.filename, &self.source), ("<facts>", &text)])
            .and_then(|p| srdqn_asp::Reasoner::new(&p, &[]))
            .map_err(|e| asp_error(py, &e))?;
        Ok(match r.solve() {
            Outcome::Satisfiable => Some(answer(&r)),
            Outcome::Unsatisfiable => None,
        })
    }
}

#[pymethods]
impl Reasoner {
    /// Parses, checks and compiles ``program``; raises :class:`AspError` (with ``file``,
    /// ``line``, ``col``) if it is rejected. ``filename`` names the program in errors.
    #[new]
    #[pyo3(
        signature = (program, inputs = Vec::new(), filename = "<program>".to_string()),
        text_signature = "(program, inputs=(), filename='<program>')"
    )]
    fn new(
        py: Python<'_>,
        program: String,
        inputs: Vec<(String, usize)>,
        filename: String,
    ) -> PyResult<Self> {
        for (name, _) in &inputs {
            if !is_constant(name) {
                return Err(PyValueError::new_err(format!(
                    "input {name:?} is not a predicate name (lowercase identifier)"
                )));
            }
        }
        let decl: Vec<(&str, usize)> = inputs.iter().map(|(n, a)| (n.as_str(), *a)).collect();
        let compiled = Program::parse_str(&filename, &program)
            .and_then(|p| srdqn_asp::Reasoner::new(&p, &decl))
            .map_err(|e| asp_error(py, &e))?;
        Ok(Reasoner {
            source: program,
            filename,
            inputs,
            compiled,
        })
    }

    /// The answer set of the program plus ``facts``, as clingo prints its shown atoms (sorted
    /// strings such as ``"do(left)"``), or ``None`` if there is none (UNSATISFIABLE).
    ///
    /// ``facts``: a str of ASP text (``"key(k). front(k)."``) or an iterable of atoms, each a
    /// str (``"front(k)"``) or a tuple ``("front", "k")`` whose str arguments are term text.
    #[pyo3(signature = (facts = None))]
    fn solve(
        &mut self,
        py: Python<'_>,
        facts: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<Vec<String>>> {
        let empty = PyTuple::empty(py);
        let facts = facts.unwrap_or(empty.as_any());
        Ok(self
            .run(py, facts)?
            .map(|atoms| atoms.into_iter().map(|(s, _, _)| s).collect()))
    }

    /// As :meth:`solve`, each atom a tuple ``(name, *args)``: ints for numbers, clingo's text
    /// for other terms (``("samecolor", "key_blue", "door_blue")``).
    #[pyo3(signature = (facts = None))]
    fn solve_tuples<'py>(
        &mut self,
        py: Python<'py>,
        facts: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Option<Vec<Bound<'py, PyTuple>>>> {
        let empty = PyTuple::empty(py);
        let facts = facts.unwrap_or(empty.as_any());
        let Some(atoms) = self.run(py, facts)? else {
            return Ok(None);
        };
        let mut out = Vec::with_capacity(atoms.len());
        for (_, name, args) in atoms {
            let mut items: Vec<Bound<'py, PyAny>> = vec![name.into_pyobject(py)?.into_any()];
            for a in args {
                items.push(a.into_pyobject(py)?);
            }
            out.push(PyTuple::new(py, items)?);
        }
        Ok(Some(out))
    }

    /// Clingo-style infos on the program (atoms that occur in no rule head, ...).
    #[getter]
    fn infos(&self) -> Vec<String> {
        self.compiled
            .infos()
            .iter()
            .map(|d| d.to_string())
            .collect()
    }

    /// The declared input predicates.
    #[getter]
    fn inputs(&self) -> Vec<(String, usize)> {
        self.inputs.clone()
    }

    /// Every predicate ``(name, arity)`` of the program and its inputs.
    fn predicates(&self) -> Vec<(String, usize)> {
        let r = &self.compiled;
        r.predicates()
            .map(|p: PredId| {
                let (n, a) = r.signature(p);
                (n.to_string(), a)
            })
            .collect()
    }
}
