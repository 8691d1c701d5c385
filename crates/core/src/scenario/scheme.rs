//! Named schemes: documented sets of the numerical settings (`[stabilization]`, the
//! influence radii of `[physics]` and `tank.wall_layers`) that a scenario takes by
//! `[stabilization] scheme = "NAME"`. The presets are data files in `assets/schemes/`.
//! A field written in the scenario file overrides its preset; a scenario that names no
//! scheme gets [`DEFAULT_SCHEME`]. [`resolved_settings`] says where each value came from
//! (`sediment-mps check` prints it).

use super::{Scenario, ScenarioError};

/// A named set of settings.
#[derive(Clone, Copy, Debug)]
pub struct Scheme {
    pub name: &'static str,
    /// One line for menus and reports.
    pub summary: &'static str,
    /// The preset: a TOML fragment with the tables `[physics]`, `[stabilization]`, `[tank]`.
    pub settings: &'static str,
}

/// The paper's scheme.
pub const PAPER_SCHEME: &str = "gotoh-fredsoe-2000";
/// The scheme of a scenario that names none.
pub const DEFAULT_SCHEME: &str = PAPER_SCHEME;

/// Every named scheme, the default first.
pub const SCHEMES: &[Scheme] = &[
    Scheme {
        name: PAPER_SCHEME,
        summary: "the paper's scheme: p̂ = min p_j gradient, number-density source, 2.1/3.1 d0 radii",
        settings: include_str!("../../../../assets/schemes/gotoh-fredsoe-2000.toml"),
    },
    Scheme {
        name: "quiet-4d0",
        summary: "the quiet scheme: corrected gradient, divergence source, shifting, 4 d0 radii",
        settings: include_str!("../../../../assets/schemes/quiet-4d0.toml"),
    },
    Scheme {
        name: "quiet-calibrated",
        summary: "the quiet scheme with half the p̂ repulsion, calibrated on the lock exchange at H/d0 = 15",
        settings: include_str!("../../../../assets/schemes/quiet-calibrated.toml"),
    },
    Scheme {
        name: "constraint-projection",
        summary: "the number-density constraint solved consistently: p ≥ 0 multipliers, antisymmetric pair forces, 2.1 d0",
        settings: include_str!("../../../../assets/schemes/constraint-projection.toml"),
    },
    Scheme {
        name: "constraint-projection-hexagonal",
        summary: "the constraint projection on a triangular packing with the weight (1 − r/re)⁶: a step that amplifies nothing; 2-D only",
        settings: include_str!("../../../../assets/schemes/constraint-projection-hexagonal.toml"),
    },
];

/// The scheme called `name`.
pub fn scheme(name: &str) -> Option<&'static Scheme> {
    SCHEMES.iter().find(|s| s.name == name)
}

/// The names of the schemes, for messages.
pub fn scheme_names() -> String {
    SCHEMES
        .iter()
        .map(|s| format!("\"{}\"", s.name))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Scheme {
    /// The preset as a TOML table (the files are the crate's own and are tested to parse).
    pub fn table(&self) -> toml::Table {
        self.settings
            .parse()
            .unwrap_or_else(|e| panic!("assets/schemes/{}.toml: {e}", self.name))
    }

    /// The dotted fields the preset sets, in file order of its tables.
    pub fn fields(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (section, table) in self.table() {
            if let Some(t) = table.as_table() {
                out.extend(t.keys().map(|k| format!("{section}.{k}")));
            }
        }
        out
    }
}

/// The dotted fields any scheme sets (the same set for every shipped scheme).
pub fn scheme_fields() -> Vec<String> {
    let mut all: Vec<String> = Vec::new();
    for s in SCHEMES {
        for f in s.fields() {
            if !all.contains(&f) {
                all.push(f);
            }
        }
    }
    all
}

/// Where a resolved setting came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// Written in the scenario file.
    File,
    /// From the preset of the scheme the file names.
    Scheme(String),
    /// From the preset of the default scheme (the file names none).
    DefaultScheme(String),
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::File => write!(f, "file"),
            Source::Scheme(n) => write!(f, "scheme {n}"),
            Source::DefaultScheme(n) => write!(f, "scheme {n} (the default: the file names none)"),
        }
    }
}

/// One setting as a run will use it.
#[derive(Clone, Debug)]
pub struct Setting {
    /// Dotted field, `stabilization.shifting`.
    pub field: String,
    /// The value, as TOML writes it.
    pub value: String,
    pub source: Source,
}

/// The scheme a parsed file names (or the default), checked.
pub(super) fn named_scheme(
    table: &toml::Table,
    file: &str,
) -> Result<(&'static Scheme, bool), ScenarioError> {
    let named = table
        .get("stabilization")
        .and_then(|s| s.as_table())
        .and_then(|s| s.get("scheme"));
    match named {
        None => Ok((scheme(DEFAULT_SCHEME).expect("the default scheme"), false)),
        Some(toml::Value::String(name)) => {
            scheme(name)
                .map(|s| (s, true))
                .ok_or_else(|| ScenarioError::Invalid {
                    file: file.to_string(),
                    field: "stabilization.scheme".into(),
                    problem: format!(
                        "unknown scheme \"{name}\"; the schemes are {}",
                        scheme_names()
                    ),
                })
        }
        Some(other) => Err(ScenarioError::Invalid {
            file: file.to_string(),
            field: "stabilization.scheme".into(),
            problem: format!(
                "must be a scheme's name (a string), not {other}; the schemes are {}",
                scheme_names()
            ),
        }),
    }
}

/// The scenario file's table with its scheme's preset filled in under every field the
/// file does not write.
pub(super) fn with_preset(
    mut table: toml::Table,
    file: &str,
) -> Result<toml::Table, ScenarioError> {
    let (scheme, _) = named_scheme(&table, file)?;
    for (section, preset) in scheme.table() {
        let Some(preset) = preset.as_table() else {
            continue;
        };
        let entry = table
            .entry(section.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        // A section the file writes as something other than a table is the parser's error
        // to report (with its position): leave it.
        if let Some(target) = entry.as_table_mut() {
            for (k, v) in preset {
                target.entry(k.clone()).or_insert_with(|| v.clone());
            }
        }
    }
    Ok(table)
}

/// Every field a scheme sets, with the value a run of `text` uses and where it came from.
pub fn resolved_settings(text: &str, file: &str) -> Result<Vec<Setting>, ScenarioError> {
    let scenario = Scenario::from_toml(text, file)?;
    let written: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ScenarioError::Parse {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
    let (scheme, named) = named_scheme(&written, file)?;
    let resolved = toml::Table::try_from(&scenario).map_err(|e| ScenarioError::Parse {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    let lookup = |t: &toml::Table, field: &str| -> Option<toml::Value> {
        let (section, key) = field.split_once('.')?;
        t.get(section)?.as_table()?.get(key).cloned()
    };
    let mut out = Vec::new();
    for field in scheme_fields() {
        let source = if lookup(&written, &field).is_some() {
            Source::File
        } else if named {
            Source::Scheme(scheme.name.to_string())
        } else {
            Source::DefaultScheme(scheme.name.to_string())
        };
        let value = lookup(&resolved, &field).map_or("(unset)".to_string(), |v| match v {
            // 0.45e-9 as such, not as 0.00000000045.
            toml::Value::Float(x) if x != 0.0 && x.abs() < 1e-3 => format!("{x:e}"),
            v => v.to_string(),
        });
        out.push(Setting {
            field,
            value,
            source,
        });
    }
    Ok(out)
}

/// The scenario text run under scheme `name` alone: every field a scheme sets is taken out
/// of the file, so the preset decides all of them (`validate --scheme NAME`). Comments and
/// everything else are kept.
pub fn with_scheme_text(text: &str, file: &str, name: &str) -> Result<String, ScenarioError> {
    if scheme(name).is_none() {
        return Err(ScenarioError::Invalid {
            file: file.to_string(),
            field: "--scheme".into(),
            problem: format!(
                "unknown scheme \"{name}\"; the schemes are {}",
                scheme_names()
            ),
        });
    }
    let mut doc = Scenario::editable(text, file)?;
    for field in scheme_fields() {
        let (section, key) = field.split_once('.').expect("dotted field");
        if let Some(t) = doc.get_mut(section).and_then(|t| t.as_table_like_mut()) {
            t.remove(key);
        }
    }
    if doc.get("stabilization").is_none() {
        doc["stabilization"] = toml_edit::table();
    }
    doc["stabilization"]["scheme"] = toml_edit::value(name);
    let out = doc.to_string();
    Scenario::from_toml(&out, &format!("{file} with --scheme {name}"))?;
    Ok(out)
}

/// The scenario text with `value` (a TOML value; a bare word is taken as a string) at the
/// dotted `field` (`TABLE.FIELD` or a top-level `FIELD`): `validate --set FIELD=VALUE`.
/// The result is parsed and checked, so a wrong field or value is an error naming it.
pub fn set_text(text: &str, file: &str, field: &str, value: &str) -> Result<String, ScenarioError> {
    let label = format!("{file} with --set {field}={value}");
    let parsed: toml_edit::Value = value
        .parse()
        .unwrap_or_else(|_| toml_edit::Value::from(value));
    let mut doc = Scenario::editable(text, file)?;
    match field.split('.').collect::<Vec<_>>()[..] {
        [key] => doc[key] = toml_edit::value(parsed),
        [section, key] => {
            if doc.get(section).is_none() {
                doc[section] = toml_edit::table();
            }
            let Some(t) = doc[section].as_table_like_mut() else {
                return Err(ScenarioError::Invalid {
                    file: label,
                    field: field.into(),
                    problem: format!("`{section}` is not a table"),
                });
            };
            t.insert(key, toml_edit::value(parsed));
        }
        _ => {
            return Err(ScenarioError::Invalid {
                file: label,
                field: field.into(),
                problem: "a field is TABLE.FIELD or FIELD".into(),
            });
        }
    }
    let out = doc.to_string();
    Scenario::from_toml(&out, &label)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::StabilizationSpec;

    const MINIMAL: &str = "name = \"t\"\n[physics]\nd0 = 0.01\n[tank]\nwidth = 0.2\nheight = 0.2\n\
        [[blocks]]\nphase = \"liquid\"\nx = [0.0, 0.2]\ny = [0.0, 0.1]\n";

    #[test]
    fn every_preset_parses_and_sets_the_same_fields() {
        let fields = SCHEMES[0].fields();
        for s in SCHEMES {
            assert_eq!(s.fields(), fields, "{}", s.name);
            let text = format!("{MINIMAL}[stabilization]\nscheme = \"{}\"\n", s.name);
            Scenario::from_toml(&text, s.name).unwrap();
        }
    }

    /// The paper's preset is the built-in defaults, so a file that names no scheme runs
    /// as before the schemes had names.
    #[test]
    fn the_paper_scheme_is_the_defaults() {
        let preset: Scenario = {
            let text = format!("{MINIMAL}[stabilization]\nscheme = \"{PAPER_SCHEME}\"\n");
            Scenario::from_toml(&text, "t").unwrap()
        };
        let d = StabilizationSpec::default();
        let st = toml::Table::try_from(&preset.stabilization).unwrap();
        let dt = toml::Table::try_from(&d).unwrap();
        for (k, v) in dt {
            assert_eq!(st.get(&k), Some(&v), "stabilization.{k}");
        }
        let bare: Scenario = toml::from_str(MINIMAL).unwrap();
        assert_eq!(
            toml::Table::try_from(&bare.physics).unwrap(),
            toml::Table::try_from(&preset.physics).unwrap()
        );
        assert_eq!(bare.tank.wall_layers, preset.tank.wall_layers);
    }

    #[test]
    fn a_written_field_overrides_the_preset_and_is_reported_as_the_files() {
        let text = format!("{MINIMAL}[stabilization]\nscheme = \"quiet-4d0\"\nshifting = 0.5\n");
        let sc = Scenario::from_toml(&text, "t").unwrap();
        assert_eq!(sc.stabilization.shifting, 0.5);
        assert_eq!(sc.physics.re_gradient, 4.0);
        assert_eq!(sc.tank.wall_layers, 6);
        let settings = resolved_settings(&text, "t").unwrap();
        let get = |f: &str| settings.iter().find(|s| s.field == f).unwrap().clone();
        assert_eq!(get("stabilization.shifting").source, Source::File);
        assert_eq!(get("stabilization.shifting").value, "0.5");
        assert_eq!(
            get("physics.re_gradient").source,
            Source::Scheme("quiet-4d0".into())
        );
        let bare = resolved_settings(MINIMAL, "t").unwrap();
        assert!(
            bare.iter()
                .all(|s| s.source == Source::DefaultScheme(DEFAULT_SCHEME.into()))
        );
    }

    #[test]
    fn an_unknown_scheme_is_an_error_that_names_the_field_and_the_schemes() {
        let text = format!("{MINIMAL}[stabilization]\nscheme = \"quiet\"\n");
        let e = Scenario::from_toml(&text, "f.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f.toml") && e.contains("stabilization.scheme"),
            "{e}"
        );
        assert!(
            e.contains("quiet-4d0") && e.contains("gotoh-fredsoe-2000"),
            "{e}"
        );
        // A wrong type is the parser's error, with the line and column.
        let text = format!("{MINIMAL}[stabilization]\nscheme = 3\n");
        let e = Scenario::from_toml(&text, "f.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("scheme = 3") && e.contains("expected a string"),
            "{e}"
        );
    }

    #[test]
    fn with_scheme_replaces_every_scheme_field_of_the_file() {
        let text = format!("{MINIMAL}[stabilization]\nshifting = 0.5\nsource_relaxation = 0.01\n");
        let out = with_scheme_text(&text, "t", "quiet-4d0").unwrap();
        let sc = Scenario::from_toml(&out, "t").unwrap();
        assert_eq!(sc.stabilization.shifting, 1.0);
        assert_eq!(sc.stabilization.source_relaxation, 0.05);
        assert!(with_scheme_text(&text, "t", "nope").is_err());
    }

    /// The window's path: a parsed scenario put under a scheme is the file run with
    /// `--scheme`.
    #[test]
    fn a_parsed_scenario_under_a_scheme_is_the_file_under_it() {
        for name in ["lock-exchange", "gotoh-fredsoe-2000", "floating-box"] {
            let (text, file) = Scenario::load_text(name).unwrap();
            let parsed = Scenario::from_toml(&text, &file).unwrap();
            for s in SCHEMES {
                let a = parsed.with_scheme(s.name, &file).unwrap();
                let b =
                    Scenario::from_toml(&with_scheme_text(&text, &file, s.name).unwrap(), &file)
                        .unwrap();
                assert_eq!(
                    format!("{:?}", a.params()),
                    format!("{:?}", b.params()),
                    "{name}"
                );
                assert_eq!(a.stabilization.scheme.as_deref(), Some(s.name));
            }
        }
    }

    #[test]
    fn set_writes_a_field_and_refuses_a_wrong_one() {
        let out = set_text(MINIMAL, "t", "stabilization.shifting", "0.5").unwrap();
        let sc = Scenario::from_toml(&out, "t").unwrap();
        assert_eq!(sc.stabilization.shifting, 0.5);
        // The value is checked as a file's is: no repulsion factor for the paper's gradient.
        let e = set_text(MINIMAL, "t", "stabilization.pressure_repulsion", "0.5").unwrap_err();
        assert!(
            e.to_string()
                .contains("--set stabilization.pressure_repulsion=0.5"),
            "{e}"
        );
        let out = set_text(MINIMAL, "t", "stabilization.wall_pressure", "extrapolated").unwrap();
        assert!(Scenario::from_toml(&out, "t").is_ok());
        let e = set_text(MINIMAL, "t", "stabilization.no_such", "1").unwrap_err();
        assert!(e.to_string().contains("no_such"), "{e}");
    }
}
