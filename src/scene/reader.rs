//! Reading scene files: the one place a scene file becomes text and TOML. [`Scene::from_file`]
//! reads a plain scene; [`SceneFile`] holds any scene file (plain, theory, multiscale) as text and
//! TOML table and deserializes the whole document or one named section from it. Every error is a
//! [`SceneError`] naming the file, the line, the field and, for TOML and schema errors, the
//! offending line under carets.

use std::fmt;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use serde::de::{DeserializeOwned, DeserializeSeed, IgnoredAny, MapAccess, Visitor};

use super::error::{locate, parse_error};
use super::overrides::{self, Override};
use super::{FrictionLawSpec, Scene, SceneError, DEFAULT_SCENE};

/// The scene text read from standard input, once read (the process reads it at most once).
static STDIN_TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();

/// The text of the scene read from standard input (`-`) by this process, if it read one: the
/// provenance of its results keeps it, as no file does.
pub fn stdin_text() -> Option<&'static str> {
    STDIN_TEXT.get().map(String::as_str)
}

/// The text of the scene file `path`, named `name` in errors: an error when it cannot be read
/// or is not UTF-8 (naming the line of the first invalid byte).
fn read_text(path: &Path, name: &str) -> Result<String, SceneError> {
    let text = read_text_of(path, name)?;
    if is_stdin(path) {
        let _ = STDIN_TEXT.set(text.clone());
    }
    Ok(text)
}

fn read_text_of(path: &Path, name: &str) -> Result<String, SceneError> {
    let bytes = if is_stdin(path) {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut bytes).map(|_| bytes)
    } else {
        std::fs::read(path)
    };
    let bytes = bytes.map_err(|e| SceneError {
        file: name.to_string(),
        line: None,
        field: String::new(),
        message: format!("cannot read the scene file: {e}"),
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        SceneError {
            file: name.to_string(),
            line: Some(line),
            field: String::new(),
            message: format!(
                "the scene file is not UTF-8 text: invalid byte 0x{:02x} at byte {at} (line {line})",
                bytes[at]
            ),
        }
    })
}

/// Whether `path` names standard input (`-`).
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The name of the scene file `path` in messages (`<stdin>` for `-`).
pub fn display_name(path: &Path) -> String {
    if is_stdin(path) {
        "<stdin>".to_string()
    } else {
        path.display().to_string()
    }
}

/// The folder that relative paths of the scene file `path` are relative to (the current
/// folder for standard input).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !is_stdin(path) && !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// `text` (the scene file `name`) with the `--set` overrides `sets` written in, typed by the
/// default scene's keys.
fn edited_text(text: &str, name: &str, sets: &[Override]) -> Result<String, SceneError> {
    let reference = toml::Value::try_from(Scene::default_scene()).expect("a scene is TOML");
    overrides::apply(text, name, sets, &reference)
}

impl Scene {
    /// Reads, parses and validates a scene file (`-`: standard input).
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        Scene::from_file_with(path, &[])
    }

    /// Reads a scene file (`-`: standard input), writes the `--set` overrides into it, then
    /// parses and validates it.
    pub fn from_file_with(path: &Path, sets: &[Override]) -> Result<Scene, SceneError> {
        let name = display_name(path);
        let text = read_text(path, &name)?;
        let mut scene = Scene::from_str_with(&text, &name, sets)?;
        scene.resolve_paths(&folder_of(path));
        Ok(scene)
    }

    /// Parses and validates scene text with the `--set` overrides `sets` written in; errors
    /// name the text's lines, or the `--set` argument that wrote the faulty value.
    pub fn from_str_with(text: &str, name: &str, sets: &[Override]) -> Result<Scene, SceneError> {
        if sets.is_empty() {
            return Scene::from_str(text, name);
        }
        let edited = edited_text(text, name, sets)?;
        Scene::from_str(&edited, name)
            .map_err(|e| overrides::relocate(e, text, &edited, name, sets))
    }

    /// `scene` with the `--set` overrides `sets` (the default scene, or one a checkpoint or
    /// a sweep folder stored, named `name` in errors).
    pub fn with_overrides(
        scene: Scene,
        name: &str,
        sets: &[Override],
    ) -> Result<Scene, SceneError> {
        if sets.is_empty() {
            return Ok(scene);
        }
        let text = if scene == Scene::default_scene() {
            DEFAULT_SCENE.to_string()
        } else {
            toml::to_string(&scene).expect("a scene serializes as TOML")
        };
        Scene::from_str_with(&text, name, sets)
    }

    /// Makes the relative file names of the scene (the friction table) relative to `folder`,
    /// the scene file's folder.
    pub fn resolve_paths(&mut self, folder: &Path) {
        if let Some(FrictionLawSpec::Table { file, .. }) = &mut self.contact.friction {
            if file.is_relative() {
                *file = folder.join(&*file);
            }
        }
        if let super::Surface::Profile { file, .. } | super::Surface::HeightMap { file } =
            &mut self.surface
        {
            if file.is_relative() {
                *file = folder.join(&*file);
            }
        }
    }

    /// The embedded default scene.
    pub fn default_scene() -> Scene {
        Scene::from_str(DEFAULT_SCENE, "<default scene>")
            .expect("the embedded default scene is valid")
    }

    /// Parses and validates scene text; `name` is used in error messages.
    pub fn from_str(text: &str, name: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| parse_error(&e, text, name))?;
        scene.validate().map_err(|(field, message)| SceneError {
            file: name.to_string(),
            line: locate(text, &field),
            field,
            message,
        })?;
        Ok(scene)
    }
}

/// A scene file read and parsed as a TOML document, not yet checked against any schema.
#[derive(Clone, Debug)]
pub struct SceneFile {
    /// The file's name in messages.
    pub name: String,
    /// The file's folder: relative paths in the scene are relative to it.
    pub folder: PathBuf,
    /// The text.
    pub text: String,
    /// The TOML document.
    pub table: toml::Table,
}

impl SceneFile {
    /// Reads `path` (`-`: standard input) as UTF-8 text and parses it as TOML.
    pub fn read(path: &Path) -> Result<SceneFile, SceneError> {
        SceneFile::read_with(path, &[])
    }

    /// Reads `path` (`-`: standard input) as UTF-8 text, writes the `--set` overrides `sets`
    /// into it and parses it as TOML.
    pub fn read_with(path: &Path, sets: &[Override]) -> Result<SceneFile, SceneError> {
        let name = display_name(path);
        let text = read_text(path, &name)?;
        if sets.is_empty() {
            return SceneFile::from_text(text, &name, &folder_of(path));
        }
        // Lines in later messages are the edited text's: the name says so.
        let text = edited_text(&text, &name, sets)?;
        SceneFile::from_text(text, &format!("{name} (edited by --set)"), &folder_of(path))
    }

    /// Parses scene text as TOML; `name` is used in messages, `folder` resolves relative paths.
    pub fn from_text(text: String, name: &str, folder: &Path) -> Result<SceneFile, SceneError> {
        let table: toml::Table = toml::from_str(&text).map_err(|e| parse_error(&e, &text, name))?;
        Ok(SceneFile {
            name: name.to_string(),
            folder: folder.to_path_buf(),
            text,
            table,
        })
    }

    /// Whether the document has the top-level table `name`.
    pub fn has_section(&self, name: &str) -> bool {
        self.table.contains_key(name)
    }

    /// The whole document as `T` (sections `T` does not name are ignored unless `T` denies
    /// unknown fields).
    pub fn sections<T: DeserializeOwned>(&self) -> Result<T, SceneError> {
        toml::from_str(&self.text).map_err(|e| parse_error(&e, &self.text, &self.name))
    }

    /// The top-level table `name` as `T` (`None` when the document has none); errors name its
    /// line and the key, the section itself as `name` (not `[name]`).
    pub fn section<T: DeserializeOwned>(&self, name: &str) -> Result<Option<T>, SceneError> {
        if !self.has_section(name) {
            return Ok(None);
        }
        let seed = NamedSection::<T> {
            name,
            section: PhantomData,
        };
        seed.deserialize(toml::de::Deserializer::new(&self.text))
            .map_err(|e| {
                let mut error = parse_error(&e, &self.text, &self.name);
                if error.field == format!("[{name}]") {
                    error.field = name.to_string();
                }
                error
            })
    }
}

/// Deserializes the top-level table `name` of a document and skips the others, so that errors
/// inside it keep their position in the text.
struct NamedSection<'a, T> {
    name: &'a str,
    section: PhantomData<T>,
}

impl<'de, T: DeserializeOwned> DeserializeSeed<'de> for NamedSection<'_, T> {
    type Value = Option<T>;

    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Option<T>, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de, T: DeserializeOwned> Visitor<'de> for NamedSection<'_, T> {
    type Value = Option<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a TOML document with a [{}] table", self.name)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Option<T>, A::Error> {
        let mut found = None;
        while let Some(key) = map.next_key::<String>()? {
            if key == self.name {
                found = Some(map.next_value::<T>()?);
            } else {
                map.next_value::<IgnoredAny>()?;
            }
        }
        Ok(found)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Geometry, Material, DEFAULT_SCENE};
    use super::*;

    #[test]
    fn default_scene_is_valid() {
        let s = Scene::default_scene();
        assert_eq!(s.geometry.dim, 2);
        assert!(matches!(s.material, Material::Viscoelastic { .. }));
    }

    #[test]
    fn validation_error_names_field_and_line() {
        let text = DEFAULT_SCENE.replace("bulk_modulus = 100.0", "bulk_modulus = -100.0");
        let e = Scene::from_str(&text, "x.toml").unwrap_err();
        assert_eq!(e.field, "material.bulk_modulus");
        let expected_line = text
            .lines()
            .position(|l| l.contains("bulk_modulus = -100.0"))
            .unwrap()
            + 1;
        assert_eq!(e.line, Some(expected_line));
        assert!(e.to_string().contains("expected a positive number"), "{e}");
    }

    #[test]
    fn unknown_key_is_rejected_with_its_line() {
        let text = DEFAULT_SCENE.replace("periods = 1 ", "periods = 1\nwavelenght = 2 ");
        let e = Scene::from_str(&text, "x.toml").unwrap_err();
        assert!(e.message.contains("unknown field `wavelenght`"), "{e}");
        let expected_line = text
            .lines()
            .position(|l| l.starts_with("wavelenght"))
            .unwrap()
            + 1;
        assert_eq!(e.line, Some(expected_line));
        assert_eq!(e.field, "[geometry]");
    }

    fn file(text: &str) -> SceneFile {
        SceneFile::from_text(text.to_string(), "s.toml", Path::new(".")).unwrap()
    }

    #[test]
    fn a_named_section_is_read_and_the_others_are_skipped() {
        let f = file(&format!("{DEFAULT_SCENE}\n[extra]\nanything = [1, 2]\n"));
        assert!(f.has_section("extra"));
        let m: Material = f.section("material").unwrap().unwrap();
        assert_eq!(m, Scene::default_scene().material);
        assert_eq!(f.section::<Material>("absent").unwrap(), None);
    }

    #[test]
    fn errors_in_a_named_section_name_its_line_key_and_carets() {
        let text = format!("{DEFAULT_SCENE}\n[extra]\nanything = 1\n");
        let line = DEFAULT_SCENE
            .lines()
            .position(|l| l.starts_with("periods = 1"))
            .unwrap()
            + 1;
        let f = file(&text.replace("periods = 1 ", "periods = \"one\" "));
        let e = f.section::<Geometry>("geometry").unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("s.toml", Some(line)));
        assert_eq!(e.field, "geometry.periods");
        assert!(e.message.contains("periods = \"one\""), "{e}");
        assert!(e.message.contains('^'), "{e}");

        let f = file(&text.replace("periods = 1 ", "periods = 1\nwavelenght = 2 "));
        let e = f.section::<Geometry>("geometry").unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(line + 1), "geometry"));
        assert!(e.message.contains("unknown field `wavelenght`"), "{e}");
    }

    #[test]
    fn a_syntax_error_names_its_line_with_carets() {
        let e =
            SceneFile::from_text("a = 1\nb = = 2\n".into(), "s.toml", Path::new(".")).unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(e.message.contains("2 | b = = 2"), "{e}");
    }
}
