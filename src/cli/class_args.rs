//! `--classes --class-names --class-names-file --preset --background
//! --ignore-index --mean-classes`: which classes the masks hold.

use std::path::{Path, PathBuf};

use clap::Args;

use affmetrics::ClassSet;
use affmetrics::evaluate::{InferredClasses, MAX_INFERRED_CLASSES};
use affmetrics::labels::Conventions;

use super::error::{CliError, usage};
use super::paths::check_inputs_exist;
use super::values::PresetArg;

/// How the classes are given (at most one of the four).
#[derive(Debug, Clone, Args)]
#[group(required = false, multiple = false)]
pub struct ClassChoice {
    /// Number of classes (ids 0..N-1, named class0, class1, …). With none
    /// of --classes, --class-names, --class-names-file, --preset, `score`
    /// and `report` infer the classes from the ids seen in the masks as they
    /// read them: 0..=the largest id (the ignore id aside; at most 1024),
    /// said on stderr and as `config.classes_inferred` in the JSON. Options
    /// that need the classes before the first mask (--per-image,
    /// --mean-classes, label maps) then ask for them, as do `sweep` (its
    /// runs share one class list) and `overlay` (it colours classes as it
    /// draws).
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
        Ok(self.conventions_for_files(file_names, n, what)?.classes)
    }

    /// [`ClassArgs::class_set_for_files`] with the preset's label
    /// conventions.
    pub fn conventions_for_files(
        &self,
        file_names: Option<Vec<String>>,
        n: usize,
        what: &str,
    ) -> Result<Conventions, CliError> {
        let fallback = match &file_names {
            Some(names) => Some(names.clone()),
            None => ClassSet::numbered(n).ok().map(|set| set.names().to_vec()),
        };
        let conventions = self.conventions_or(fallback)?;
        let set = &conventions.classes;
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
        Ok(conventions)
    }

    /// The class set of [`ClassArgs::conventions`], with names to fall back
    /// on (e.g. read from a file) when no class option is given.
    pub fn class_set_or(&self, fallback: Option<Vec<String>>) -> Result<ClassSet, CliError> {
        Ok(self.conventions_or(fallback)?.classes)
    }

    /// The class set and the preset's label conventions, as one value, or a
    /// usage error explaining what does not fit: a preset's
    /// [`Conventions`] (or those of the classes given by count or name; one
    /// of `--classes`, `--class-names`, `--class-names-file`, `--preset` is
    /// required), overridden by `--background`, `--ignore-index` and
    /// `--mean-classes`.
    pub fn conventions(&self) -> Result<Conventions, CliError> {
        self.conventions_or(None)
    }

    /// [`ClassArgs::conventions`] with names to fall back on when no class
    /// option is given.
    fn conventions_or(&self, fallback: Option<Vec<String>>) -> Result<Conventions, CliError> {
        let c = &self.choice;
        let none_given = c.classes.is_none()
            && c.class_names.is_none()
            && c.class_names_file.is_none()
            && c.preset.is_none();
        let named = |names: Vec<String>| ClassSet::named(names).map(Conventions::new);
        let mut conventions = if none_given {
            match fallback {
                Some(names) => named(names),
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
            ClassSet::numbered(n).map(Conventions::new)
        } else if let Some(names) = &c.class_names {
            named(names.iter().map(|s| s.trim().to_string()).collect())
        } else if let Some(file) = &c.class_names_file {
            // A path argument that does not exist is exit 2 in every command.
            check_inputs_exist(&[file])?;
            // A file that cannot be read, or holds bad names, is a data error.
            named(ClassSet::read_names(file)?)
        } else {
            Ok(affmetrics::Preset::from(c.preset.unwrap_or(PresetArg::Umd)).conventions())
        }
        .map_err(|e| usage(e.to_string()))?;
        // Given options override the preset's (or a class list's background
        // 0 and no ignore id).
        let mut set = conventions.classes;
        if let Some(background) = self.background_given()? {
            set = set
                .with_background(background)
                .map_err(|e| usage(e.to_string()))?;
        }
        if let Some(ignore) = self.ignore_index {
            set = set
                .with_ignore(Some(ignore))
                .map_err(|e| usage(e.to_string()))?;
        }
        if let Some(items) = &self.mean_classes {
            set = set
                .with_mean_class_items(items)
                .map_err(|e| usage(format!("--mean-classes: {e}")))?;
        }
        conventions.classes = set;
        Ok(conventions)
    }

    /// The conventions, and whether the run infers the classes: with no
    /// option naming them (`--classes`, `--class-names`,
    /// `--class-names-file`, `--preset`), the fewest classes an inferring
    /// run starts from (those up to the background id), with
    /// `--background` and `--ignore-index`.
    pub fn conventions_or_inferred(&self) -> Result<(Conventions, bool), CliError> {
        let c = &self.choice;
        let named = c.classes.is_some()
            || c.class_names.is_some()
            || c.class_names_file.is_some()
            || c.preset.is_some();
        if named {
            return Ok((self.conventions()?, false));
        }
        if self.mean_classes.is_some() {
            return Err(usage(
                "--mean-classes picks among named classes: name them too (--classes N, --class-names, --preset)",
            ));
        }
        let background = self.background_given()?.unwrap_or(Some(0));
        let least = background.map_or(1, |b| usize::from(b) + 1);
        if least > MAX_INFERRED_CLASSES {
            return Err(usage(format!(
                "--background {}: the classes inferred are at most {MAX_INFERRED_CLASSES}; name them with --classes N",
                least - 1
            )));
        }
        let set = ClassSet::numbered(least)
            .and_then(|s| s.with_background(background))
            .and_then(|s| s.with_ignore(self.ignore_index))
            .map_err(|e| usage(e.to_string()))?;
        Ok((Conventions::new(set), true))
    }

    /// The conventions, for a command that needs the classes named: with
    /// no option naming them, a usage error that says `why` they cannot be
    /// inferred there.
    pub fn named_conventions(&self, why: &str) -> Result<Conventions, CliError> {
        match self.conventions_or_inferred()? {
            (conventions, false) => Ok(conventions),
            (_, true) => Err(usage(format!(
                "say which classes the masks hold: --classes N, --class-names a,b,c, --class-names-file FILE, or --preset umd|choc|cityscapes|ade20k ({why})"
            ))),
        }
    }

    /// `--background` as given (`Some(None)`: `none`), `None` when not given.
    fn background_given(&self) -> Result<Option<Option<u16>>, CliError> {
        Ok(match self.background.as_deref().map(str::trim) {
            None => None,
            Some("none" | "None" | "") => Some(None),
            Some(s) => Some(Some(s.parse::<u16>().map_err(|_| {
                usage(format!(
                    "--background takes a class id or `none`, not {s:?}"
                ))
            })?)),
        })
    }

    /// The files the class options read (`--class-names-file`), which the
    /// output guard protects like every other input.
    pub fn files(&self) -> impl Iterator<Item = &Path> {
        self.choice.class_names_file.as_deref().into_iter()
    }
}

/// Says on stderr (unless `quiet`) what classes a run inferred, and warns
/// of an id that looks like an ignore label.
pub fn tell_inferred(found: Option<&InferredClasses>, quiet: bool) {
    if let (Some(found), false) = (found, quiet) {
        eprintln!("note: {}", found.message());
        if let Some(w) = found.warning() {
            eprintln!("warning: {w}");
        }
    }
}

/// Refuses, when the classes are inferred, each option given that needs
/// them up front: `options` pairs a flag with whether it was given.
pub fn refuse_when_inferred(inferred: bool, options: &[(&str, bool)]) -> Result<(), CliError> {
    match options.iter().find(|(_, given)| inferred && *given) {
        Some((flag, _)) => Err(usage(format!(
            "{flag} needs the classes before the first image is read, but with no class option they are inferred from the ids seen as the run goes: name them with --classes N, --class-names or --preset"
        ))),
        None => Ok(()),
    }
}
