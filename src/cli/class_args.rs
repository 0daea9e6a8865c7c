//! `--classes --class-names --class-names-file --preset --background
//! --ignore-index --mean-classes`: which classes the masks hold.

use std::path::{Path, PathBuf};

use clap::Args;

use affmetrics::{ClassSet, Preset};

use super::error::{CliError, usage};
use super::paths::check_inputs_exist;
use super::values::PresetArg;

/// How the classes are given (at most one of the four).
#[derive(Debug, Clone, Args)]
#[group(required = false, multiple = false)]
pub struct ClassChoice {
    /// Number of classes (ids 0..N-1, named class0, class1, …).
    #[arg(long, value_name = "N")]
    pub classes: Option<usize>,
    /// Comma-separated class names in id order (the count is implied).
    #[arg(long, value_name = "A,B,C", value_delimiter = ',')]
    pub class_names: Option<Vec<String>>,
    /// Class names in id order from FILE: one name per line, or a JSON
    /// list of strings (`.json`).
    #[arg(long, value_name = "FILE")]
    pub class_names_file: Option<PathBuf>,
    /// A preset: the classes of a dataset and its conventions (background,
    /// ignore id, reduce-zero-label); explicit options override them.
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
}

/// Class options shared by the commands that read label masks.
#[derive(Debug, Clone, Args)]
pub struct ClassArgs {
    #[command(flatten)]
    pub choice: ClassChoice,
    /// The background class id, left out of means and of the default table
    /// rows; `none` makes every class count. Default: 0, or the preset's
    /// (none for cityscapes and ade20k).
    #[arg(long, value_name = "ID|none")]
    pub background: Option<String>,
    /// Annotation pixels with this id count in no measure (e.g. 255). It must
    /// not be a class id. Default: none, or the preset's (255 for
    /// cityscapes and ade20k).
    #[arg(long, value_name = "ID")]
    pub ignore_index: Option<u16>,
    /// The classes that enter the means (ids or names, comma-separated), in
    /// place of every class but the background. `id:N` and `name:TEXT` say
    /// which is meant; a bare item that is an id and also another class's
    /// name is refused as ambiguous.
    #[arg(long, value_name = "A,B,…", value_delimiter = ',')]
    pub mean_classes: Option<Vec<String>>,
}

impl ClassArgs {
    /// Whether any class option was given (not only the defaults).
    pub fn given(&self) -> bool {
        let c = &self.choice;
        c.classes.is_some()
            || c.class_names.is_some()
            || c.class_names_file.is_some()
            || c.preset.is_some()
            || self.background.as_deref().is_some_and(|b| b.trim() != "0")
            || self.ignore_index.is_some()
            || self.mean_classes.is_some()
    }

    /// The class set of files that hold `n` classes, named `file_names` when
    /// the files name them (`what` says which files, for messages). Class
    /// options may add what the files lack (names, background, ignore id)
    /// but never contradict them: a count or names that differ are refused.
    pub fn class_set_for_files(
        &self,
        file_names: Option<Vec<String>>,
        n: usize,
        what: &str,
    ) -> Result<ClassSet, CliError> {
        let fallback = match &file_names {
            Some(names) => Some(names.clone()),
            None => ClassSet::numbered(n).ok().map(|set| set.names().to_vec()),
        };
        let set = self.class_set_or(fallback)?;
        if set.len() != n {
            return Err(usage(format!(
                "{what}: {n} classes, but the class options name {}",
                set.len()
            )));
        }
        let named = self.choice.class_names.is_some()
            || self.choice.class_names_file.is_some()
            || self.choice.preset.is_some();
        if let (Some(file_names), true) = (&file_names, named) {
            if set.names() != file_names.as_slice() {
                return Err(usage(format!(
                    "{what}: the classes are named [{}] but the class options say [{}]: \
                     drop the class options (the names are in the file), or relabel the file itself",
                    file_names.join(", "),
                    set.names().join(", ")
                )));
            }
        }
        Ok(set)
    }

    /// Builds the class set, or a usage error explaining what does not fit.
    /// One of `--classes`, `--class-names`, `--preset` is required.
    pub fn class_set(&self) -> Result<ClassSet, CliError> {
        self.class_set_or(None)
    }

    /// Like [`ClassArgs::class_set`], but with names to fall back on (e.g.
    /// read from a file) when no class option is given.
    pub fn class_set_or(&self, fallback: Option<Vec<String>>) -> Result<ClassSet, CliError> {
        let c = &self.choice;
        let none_given = c.classes.is_none()
            && c.class_names.is_none()
            && c.class_names_file.is_none()
            && c.preset.is_none();
        let set = if none_given {
            match fallback {
                Some(names) => ClassSet::named(names),
                None => {
                    return Err(usage(
                        "say which classes the masks hold: --classes N, --class-names a,b,c, --class-names-file FILE, or --preset umd|choc|cityscapes|ade20k",
                    ));
                }
            }
        } else if let Some(n) = c.classes {
            if n == 0 {
                return Err(usage("--classes must be at least 1"));
            }
            ClassSet::numbered(n)
        } else if let Some(names) = &c.class_names {
            ClassSet::named(names.iter().map(|s| s.trim().to_string()).collect())
        } else if let Some(file) = &c.class_names_file {
            // A path argument that does not exist is exit 2 in every command.
            check_inputs_exist(&[file])?;
            ClassSet::named(ClassSet::read_names(file)?)
        } else {
            Ok(ClassSet::preset(c.preset.unwrap_or(PresetArg::Umd).into()))
        }
        .map_err(|e| usage(e.to_string()))?;
        let preset = c.preset.map(Preset::from);
        let background = match self.background.as_deref().map(str::trim) {
            Some("none" | "None" | "") => None,
            Some(s) => Some(s.parse::<u16>().map_err(|_| {
                usage(format!(
                    "--background takes a class id or `none`, not {s:?}"
                ))
            })?),
            None => preset.map_or(Some(0), Preset::background),
        };
        let ignore = self.ignore_index.or(preset.and_then(Preset::ignore));
        let set = set
            .with_background(background)
            .and_then(|s| s.with_ignore(ignore))
            .map_err(|e| usage(e.to_string()))?;
        match &self.mean_classes {
            None => Ok(set),
            Some(list) => affmetrics::run::with_mean_classes(set, list)
                .map_err(|e| usage(e.message(affmetrics::run::Spelling::Flags))),
        }
    }

    /// The files the class options read (`--class-names-file`), which the
    /// output guard protects like every other input.
    pub fn files(&self) -> impl Iterator<Item = &Path> {
        self.choice.class_names_file.as_deref().into_iter()
    }

    /// The preset given, if any.
    pub fn preset(&self) -> Option<Preset> {
        self.choice.preset.map(Preset::from)
    }
}
