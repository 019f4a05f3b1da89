//! Scene keys set on the command line: `--set section.key=value` (repeatable) edits the scene's
//! TOML text before it is parsed, so that the edited scene is checked like a file.
//!
//! A key is a dotted path, with `[i]` for an entry of an array of tables
//! (`material.branches[0].relaxation_time`). The value is typed by the schema: a key the
//! default scene (or the edited scene itself) has takes that key's type, so `--set title=demo`
//! is a string and `--set loading.velocity=3` a number; a key neither has is read as a TOML
//! value, else as a string. A missing section is added at the end of the text; the other lines
//! keep their numbers, so that errors in them still point at the file's lines, and an error in
//! a value that `--set` wrote names the `--set` argument instead of a line.

use toml_edit::{DocumentMut, Item, TableLike, Value};

use super::SceneError;

/// One step of a key's path.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// One `--set KEY=VALUE` argument, parsed.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The argument as given (`loading.velocity=3`).
    pub argument: String,
    /// The dotted key (`loading.velocity`).
    pub key: String,
    path: Vec<Segment>,
    /// The value's text (`3`).
    pub value: String,
}

impl Override {
    /// Parses `KEY=VALUE`; an error names the argument and what was expected.
    pub fn parse(argument: &str) -> Result<Override, String> {
        let bad = |why: &str| format!("--set {argument}: {why}");
        let (key, value) = argument
            .split_once('=')
            .ok_or_else(|| bad("expected SECTION.KEY=VALUE (for example loading.velocity=3)"))?;
        let key = key.trim();
        let value = value.trim();
        if key.is_empty() {
            return Err(bad("no key before `=`"));
        }
        let mut path = Vec::new();
        for part in key.split('.') {
            let (name, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            let bare = !name.is_empty()
                && name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if !bare {
                return Err(bad(&format!(
                    "`{part}` is not a key (keys are letters, digits, `_` and `-`, joined by `.`, \
                     with [i] for an entry of an array)"
                )));
            }
            path.push(Segment::Key(name.to_string()));
            while !rest.is_empty() {
                let close = rest
                    .find(']')
                    .ok_or_else(|| bad("an index `[` without `]`"))?;
                let index = rest[1..close].trim().parse::<usize>().map_err(|_| {
                    bad(&format!(
                        "`{}` is not an index (expected a whole number ≥ 0)",
                        &rest[1..close]
                    ))
                })?;
                path.push(Segment::Index(index));
                rest = &rest[close + 1..];
                if !rest.is_empty() && !rest.starts_with('[') {
                    return Err(bad(&format!("unexpected `{rest}` after an index")));
                }
            }
        }
        Ok(Override {
            argument: argument.to_string(),
            key: key.to_string(),
            path,
            value: value.to_string(),
        })
    }

    /// Parses every argument.
    pub fn parse_all(arguments: &[String]) -> Result<Vec<Override>, String> {
        arguments.iter().map(|a| Override::parse(a)).collect()
    }

    /// The value as the schema types it: the type of `reference` (the key's value in the
    /// default scene or in the edited one) when there is one.
    fn typed_value(&self, reference: Option<&toml::Value>) -> Result<Value, String> {
        let text = self.value.as_str();
        let literal = || text.parse::<Value>().ok();
        let expected = |what: &str, example: &toml::Value| {
            format!(
                "--set {}: {} expects {what} (like {}), found `{}`",
                self.argument,
                self.key,
                super::echo(&example.to_string()),
                super::echo(text)
            )
        };
        match reference {
            Some(r @ toml::Value::Float(_)) => text
                .parse::<f64>()
                .ok()
                .or_else(|| literal().and_then(|v| v.as_float()))
                .map(Value::from)
                .ok_or_else(|| expected("a number", r)),
            Some(r @ toml::Value::Integer(_)) => text
                .parse::<i64>()
                .ok()
                .or_else(|| {
                    // 1e6 is a whole number too.
                    text.parse::<f64>()
                        .ok()
                        .filter(|x| x.fract() == 0.0 && x.abs() < 9.0e15)
                        .map(|x| x as i64)
                })
                .map(Value::from)
                .ok_or_else(|| expected("a whole number", r)),
            Some(r @ toml::Value::Boolean(_)) => match text {
                "true" => Ok(Value::from(true)),
                "false" => Ok(Value::from(false)),
                _ => Err(expected("true or false", r)),
            },
            Some(toml::Value::String(_)) => Ok(match literal() {
                Some(v @ Value::String(_)) => v,
                _ => Value::from(text),
            }),
            Some(r @ toml::Value::Array(_)) => {
                let bracketed = if text.starts_with('[') {
                    text.to_string()
                } else {
                    format!("[{text}]")
                };
                match bracketed.parse::<Value>() {
                    Ok(v @ Value::Array(_)) => Ok(v),
                    _ => Err(expected("a list (`a,b,c` or a TOML array)", r)),
                }
            }
            Some(toml::Value::Table(t)) => match literal() {
                Some(v @ Value::InlineTable(_)) => Ok(v),
                _ => {
                    let mut keys: Vec<&String> = t.keys().collect();
                    keys.sort();
                    Err(format!(
                        "--set {}: {} is a section, not a value: set one of its keys ({})",
                        self.argument,
                        self.key,
                        keys.iter()
                            .map(|k| format!("{}.{k}", self.key))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                }
            },
            Some(toml::Value::Datetime(_)) | None => {
                Ok(literal().unwrap_or_else(|| Value::from(text)))
            }
        }
    }
}

/// The value at `path` in `doc`, if any (the first entry of an array stands for any index).
fn lookup<'a>(doc: &'a toml::Value, path: &[Segment]) -> Option<&'a toml::Value> {
    let mut v = doc;
    for s in path {
        v = match (s, v) {
            (Segment::Key(k), toml::Value::Table(t)) => t.get(k)?,
            (Segment::Index(i), toml::Value::Array(a)) => a.get(*i).or_else(|| a.first())?,
            _ => return None,
        };
    }
    Some(v)
}

/// Writes `value` at `path` inside `table`; an error says which part of the path is not there.
fn set_path(
    table: &mut dyn TableLike,
    path: &[Segment],
    done: &str,
    value: Value,
) -> Result<(), String> {
    let Some(Segment::Key(key)) = path.first() else {
        return Err(format!("{done} is a list: give an index, {done}[0]"));
    };
    let here = if done.is_empty() {
        key.clone()
    } else {
        format!("{done}.{key}")
    };
    match path.get(1) {
        None => {
            if let Some(Item::Table(_) | Item::ArrayOfTables(_)) = table.get(key) {
                return Err(format!(
                    "{here} is a section, not a value: set one of its keys"
                ));
            }
            match table.get_mut(key) {
                Some(Item::Value(old)) => {
                    let decor = old.decor().clone();
                    *old = value;
                    *old.decor_mut() = decor;
                }
                _ => {
                    table.insert(key, Item::Value(value));
                }
            }
            Ok(())
        }
        Some(Segment::Key(_)) => {
            if table.get(key).is_none() {
                let mut t = toml_edit::Table::new();
                t.set_implicit(false);
                table.insert(key, Item::Table(t));
            }
            let inner = table
                .get_mut(key)
                .and_then(Item::as_table_like_mut)
                .ok_or_else(|| format!("{here} is a value, not a section"))?;
            set_path(inner, &path[1..], &here, value)
        }
        Some(Segment::Index(i)) => {
            let shown = format!("{here}[{i}]");
            let beyond = |n: usize| {
                format!(
                    "{here} has {n} entries (indices 0 to {}): there is no {shown}",
                    n.saturating_sub(1)
                )
            };
            match table.get_mut(key) {
                Some(Item::ArrayOfTables(a)) => {
                    let n = a.len();
                    let t = a.get_mut(*i).ok_or_else(|| beyond(n))?;
                    if path.len() == 2 {
                        return Err(format!("{shown} is a table: set one of its keys"));
                    }
                    set_path(t, &path[2..], &shown, value)
                }
                Some(Item::Value(Value::Array(a))) => {
                    let n = a.len();
                    let entry = a.get_mut(*i).ok_or_else(|| beyond(n))?;
                    if path.len() == 2 {
                        let decor = entry.decor().clone();
                        *entry = value;
                        *entry.decor_mut() = decor;
                        return Ok(());
                    }
                    let t = entry
                        .as_inline_table_mut()
                        .ok_or_else(|| format!("{shown} is a value, not a table"))?;
                    set_path(t, &path[2..], &shown, value)
                }
                Some(_) => Err(format!("{here} is not a list")),
                None => Err(format!("{here} is not in the scene: no entry {i} to set")),
            }
        }
    }
}

/// `text` (the scene file `name`) with the overrides written into it. `reference` types the
/// values (the default scene as TOML); the edited text itself types the keys it has that
/// `reference` lacks.
pub fn apply(
    text: &str,
    name: &str,
    sets: &[Override],
    reference: &toml::Value,
) -> Result<String, SceneError> {
    let fail = |o: &Override, message: String| SceneError {
        file: format!("--set {}", o.argument),
        line: None,
        field: String::new(),
        message: message
            .strip_prefix(&format!("--set {}: ", o.argument))
            .map(str::to_string)
            .unwrap_or(message),
    };
    // Syntax errors of the file itself, with its lines.
    let own: toml::Table =
        toml::from_str(text).map_err(|e| super::error::parse_error(&e, text, name))?;
    let own = toml::Value::Table(own);
    let mut doc: DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| SceneError {
        file: name.to_string(),
        line: None,
        field: String::new(),
        message: e.to_string(),
    })?;
    for o in sets {
        let typing = lookup(reference, &o.path).or_else(|| lookup(&own, &o.path));
        let value = o.typed_value(typing).map_err(|m| fail(o, m))?;
        set_path(doc.as_table_mut(), &o.path, "", value).map_err(|m| fail(o, format!("{m}")))?;
    }
    Ok(doc.to_string())
}

/// The lines of `edited` mapped to the lines of `original` they are unchanged copies of (1-based;
/// `None` for a line an override wrote or moved): the longest common subsequence of the lines.
pub fn line_map(original: &str, edited: &str) -> Vec<Option<usize>> {
    let a: Vec<&str> = original.lines().collect();
    let b: Vec<&str> = edited.lines().collect();
    let (n, m) = (a.len(), b.len());
    // lcs[i][j]: the longest common subsequence of a[i..] and b[j..].
    let mut lcs = vec![vec![0u32; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i][j] = if a[i] == b[j] {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    let mut map = vec![None; m];
    let (mut i, mut j) = (0, 0);
    while i < n && j < m {
        if a[i] == b[j] {
            map[j] = Some(i + 1);
            i += 1;
            j += 1;
        } else if lcs[i + 1][j] >= lcs[i][j + 1] {
            i += 1;
        } else {
            j += 1;
        }
    }
    map
}

/// An error in the edited text `edited` of the scene file `name` (text `original`), told in
/// the file's terms: at a line of the file, or at the `--set` argument that wrote the line.
pub fn relocate(
    mut error: SceneError,
    original: &str,
    edited: &str,
    name: &str,
    sets: &[Override],
) -> SceneError {
    let culprit = |line: &str| {
        sets.iter().rev().find(|o| {
            o.path.iter().any(|s| match s {
                Segment::Key(k) => line.contains(k.as_str()),
                Segment::Index(_) => false,
            })
        })
    };
    let by_field = sets.iter().rev().find(|o| {
        !error.field.is_empty()
            && (error.field == o.key
                || error.field.trim_start_matches('[').trim_end_matches(']') == o.key)
    });
    let map = line_map(original, edited);
    let edited_line = error
        .line
        .and_then(|l| edited.lines().nth(l.saturating_sub(1)));
    let mapped = error
        .line
        .and_then(|l| map.get(l.saturating_sub(1)).copied().flatten());
    let from_set = by_field.or_else(|| match (mapped, edited_line) {
        (None, Some(line)) => culprit(line).or(sets.last()),
        _ => None,
    });
    match (from_set, mapped) {
        (Some(o), _) if by_field.is_some() || mapped.is_none() => {
            // The line under carets is one of the edited text, not of the file: left out.
            error.file = format!("--set {}", o.argument);
            error.line = None;
            if let Some(cut) = error.message.find("\n") {
                error.message.truncate(cut);
            }
        }
        (_, Some(l)) => {
            error.file = name.to_string();
            error.line = Some(l);
        }
        _ => {
            error.file = name.to_string();
        }
    }
    error
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, DEFAULT_SCENE};

    fn reference() -> toml::Value {
        toml::Value::try_from(Scene::default_scene()).unwrap()
    }

    fn set(text: &str, args: &[&str]) -> Result<String, SceneError> {
        let sets: Vec<Override> = args.iter().map(|a| Override::parse(a).unwrap()).collect();
        apply(text, "s.toml", &sets, &reference())
    }

    #[test]
    fn a_value_replaces_the_key_on_its_line() {
        let edited = set(DEFAULT_SCENE, &["loading.velocity=3", "title=demo run"]).unwrap();
        let s = Scene::from_str(&edited, "s").unwrap();
        assert_eq!(s.loading.velocity, 3.0);
        assert_eq!(s.title, "demo run");
        assert_eq!(edited.lines().count(), DEFAULT_SCENE.lines().count());
        let line = |t: &str, key: &str| t.lines().position(|l| l.starts_with(key));
        assert_eq!(
            line(&edited, "velocity ="),
            line(DEFAULT_SCENE, "velocity =")
        );
    }

    #[test]
    fn values_are_typed_by_the_schema() {
        // An integer for a real, a real written as 1e2 for an integer, a bare word for a string.
        let edited = set(
            DEFAULT_SCENE,
            &[
                "material.shear_modulus=2",
                "loading.pressure_steps=1e1",
                "discretization.locking=none",
                "material.branches[0].relaxation_time=0.02",
            ],
        )
        .unwrap();
        let s = Scene::from_str(&edited, "s").unwrap();
        assert_eq!(s.loading.pressure_steps, 10);
        match &s.material {
            crate::scene::Material::Viscoelastic {
                shear_modulus,
                branches,
                ..
            } => {
                assert_eq!(*shear_modulus, 2.0);
                assert_eq!(branches[0].relaxation_time, 0.02);
            }
            m => panic!("{m:?}"),
        }
        let e = set(DEFAULT_SCENE, &["loading.velocity=fast"]).unwrap_err();
        assert_eq!(e.file, "--set loading.velocity=fast");
        assert!(e.message.contains("expects a number"), "{e}");
        let e = set(DEFAULT_SCENE, &["loading.pressure_steps=2.5"]).unwrap_err();
        assert!(e.message.contains("expects a whole number"), "{e}");
        let e = set(DEFAULT_SCENE, &["loading=3"]).unwrap_err();
        assert!(e.message.contains("loading.velocity"), "{e}");
        let e = set(DEFAULT_SCENE, &["material.branches[4].modulus=1"]).unwrap_err();
        assert!(e.message.contains("has 1 entries"), "{e}");
    }

    #[test]
    fn a_missing_section_is_added_at_the_end() {
        let text = DEFAULT_SCENE.replace(
            "[solver]\npetsc_options = \"-ksp_type preonly -pc_type lu\"",
            "",
        );
        let edited = set(
            &text,
            &["solver.petsc_options=-pc_type lu", "output.vtk_every=2"],
        )
        .unwrap();
        let s = Scene::from_str(&edited, "s").unwrap();
        assert_eq!(s.solver.petsc_options, "-pc_type lu");
        assert_eq!(s.output.vtk_every, 2);
        assert!(edited.starts_with(text.trim_end()), "{edited}");
    }

    #[test]
    fn malformed_arguments_are_refused_by_name() {
        for (arg, why) in [
            ("loading.velocity", "expected SECTION.KEY=VALUE"),
            ("=3", "no key"),
            ("loading..velocity=3", "is not a key"),
            ("material.branches[x].modulus=1", "is not an index"),
        ] {
            let e = Override::parse(arg).unwrap_err();
            assert!(e.contains(arg) && e.contains(why), "{arg}: {e}");
        }
    }

    #[test]
    fn errors_point_at_the_file_or_at_the_argument() {
        let sets = vec![Override::parse("loading.velocty=3").unwrap()];
        let edited = apply(DEFAULT_SCENE, "s.toml", &sets, &reference()).unwrap();
        let e = Scene::from_str(&edited, "s.toml").unwrap_err();
        let e = relocate(e, DEFAULT_SCENE, &edited, "s.toml", &sets);
        assert_eq!(e.file, "--set loading.velocty=3", "{e}");
        assert!(e.message.contains("did you mean `velocity`"), "{e}");

        // An error elsewhere keeps the file's line although a line was added above it.
        let bad = DEFAULT_SCENE.replace("max_cutbacks = 6", "max_cutbacks = 6\nbogus = 1");
        let sets = vec![Override::parse("geometry.extra_key=1").unwrap()];
        let edited = apply(&bad, "s.toml", &sets, &reference()).unwrap();
        let e = Scene::from_str(&edited, "s.toml").unwrap_err();
        let e = relocate(e, &bad, &edited, "s.toml", &sets);
        // The first unknown key is the one --set added to [geometry].
        assert_eq!(e.file, "--set geometry.extra_key=1", "{e}");
        let sets = vec![Override::parse("geometry.periods=2").unwrap()];
        let edited = apply(&bad, "s.toml", &sets, &reference()).unwrap();
        let e = Scene::from_str(&edited, "s.toml").unwrap_err();
        let e = relocate(e, &bad, &edited, "s.toml", &sets);
        let line = bad.lines().position(|l| l.starts_with("bogus")).unwrap() + 1;
        assert_eq!((e.file.as_str(), e.line), ("s.toml", Some(line)), "{e}");
    }
}
