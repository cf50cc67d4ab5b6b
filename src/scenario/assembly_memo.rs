//! The last parameter file parsed on this thread, remembered.
//!
//! A campaign builds its scenario once per run, with the run's overrides, and most campaigns
//! change nothing in the parameter file: parsing and checking it again (`minerva.toml`, every
//! value with its unit, status and source) was the largest part of a run's set-up, about 5 M
//! instructions. [`parse_assembly_with`] is a pure function of the file's path, its text and
//! the texts its reader returns for the files it imports (`models_from`), so an equal call gives
//! an equal result (and so does the check of its units): the memo keeps the last call's inputs
//! and result and returns a clone when the path and the text are equal and every import reads
//! back equal (each import is read again on every call, so an edited import is parsed afresh).
//! Errors are never remembered, and a file whose units do not check is an error. A miss
//! costs one clone of the result and the texts more than the parse (a campaign whose overrides
//! change the parameter file misses on every run).

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use crate::base::error::ConfigError;
use crate::model::composition::{ComposedBody, Coupling, compose};
use crate::model::dynamics::ModelError;
use crate::scenario::assembly::{Assembly, parse_assembly_with};

/// One call's inputs and result.
struct Parsed {
    file: PathBuf,
    text: String,
    /// Each file the reader was asked for, with the text it returned, in the order asked.
    imports: Vec<(PathBuf, String)>,
    assembly: Assembly,
    /// The composition of `assembly`'s parts, by coupling, once asked for
    /// ([`remembered_assembly_composed`]).
    bodies: Vec<(Coupling, ComposedBody)>,
}

thread_local! {
    static LAST: RefCell<Option<Parsed>> = const { RefCell::new(None) };
    /// How many calls on this thread returned the remembered result (for the tests).
    #[cfg(test)]
    static HITS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    /// How many compositions were the remembered one (for the tests).
    #[cfg(test)]
    static BODY_HITS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// [`parse_assembly_with`]`(file, text, read)` with its records' units checked (a unit that
/// contradicts its key's, [`crate::scenario::param::ParamLog::unit_slip`], is refused with the
/// file and key), remembered for the last call on this thread (see the module's documentation).
pub(crate) fn remembered_assembly(
    file: &Path,
    text: &str,
    read: &dyn Fn(&Path) -> Result<String, ConfigError>,
) -> Result<Assembly, ConfigError> {
    let hit = LAST.with_borrow(|last| {
        let p = last.as_ref()?;
        // the path as spelled (`a/./b` is another key): it names the file in the result
        let same = p.file.as_os_str() == file.as_os_str()
            && p.text == text
            && p.imports.iter().all(|(path, was)| read(path).is_ok_and(|now| now == *was));
        same.then(|| p.assembly.clone())
    });
    if let Some(assembly) = hit {
        #[cfg(test)]
        HITS.set(HITS.get() + 1);
        return Ok(assembly);
    }
    let imports = RefCell::new(Vec::new());
    let recording = |p: &Path| {
        let t = read(p)?;
        imports.borrow_mut().push((p.to_path_buf(), t.clone()));
        Ok(t)
    };
    let mut assembly = parse_assembly_with(file, text, &recording)?;
    // a unit that contradicts its key's is refused here, once per parse (a remembered assembly
    // passed it)
    if let Some((key, why)) = assembly.log.unit_slip() {
        return Err(ConfigError::new(file, key, why));
    }
    // checked: its records become one shared block, which every clone shares
    assembly.log = std::mem::take(&mut assembly.log).into_checked();
    LAST.set(Some(Parsed {
        file: file.to_path_buf(),
        text: text.to_string(),
        imports: imports.into_inner(),
        assembly: assembly.clone(),
        bodies: Vec::new(),
    }));
    Ok(assembly)
}

/// [`remembered_assembly`] and the composition of its parts with `coupling`
/// ([`compose`]`(assembly.parts, coupling)`, a pure function of them), remembered with it: a
/// campaign's runs that leave the parameter file alone compose the same parts every run. A
/// composition that fails is not remembered (each call composes again and fails alike).
pub(crate) fn remembered_assembly_composed(
    file: &Path,
    text: &str,
    read: &dyn Fn(&Path) -> Result<String, ConfigError>,
    coupling: Coupling,
) -> Result<(Assembly, Result<ComposedBody, ModelError>), ConfigError> {
    let assembly = remembered_assembly(file, text, read)?;
    // the thread's last entry is now this assembly's: a hit returned it, a miss stored it
    let body = LAST.with_borrow_mut(|last| {
        let entry = last.as_mut().filter(|p| p.file.as_os_str() == file.as_os_str() && p.text == text);
        if let Some(b) = entry.as_ref().and_then(|p| p.bodies.iter().find(|(c, _)| *c == coupling)) {
            #[cfg(test)]
            BODY_HITS.set(BODY_HITS.get() + 1);
            return Ok(b.1.clone());
        }
        let body = compose(assembly.parts.clone(), coupling)?;
        if let Some(p) = entry {
            p.bodies.push((coupling, body.clone()));
        }
        Ok(body)
    });
    Ok((assembly, body))
}

#[cfg(test)]
mod tests {
    use super::*;

    const PARAMS: &str = include_str!("../../params/minerva.toml");
    const BOX: &str = include_str!("../../params/three-minerva-box.toml");

    /// The parse as the memo's callers would see it without the memo (`Debug` prints every
    /// value, each float in its shortest round-trip form, so equal text is equal bits).
    fn fresh(file: &Path, text: &str, read: &dyn Fn(&Path) -> Result<String, ConfigError>) -> String {
        // its log as the memo holds it: one checked block (the same records)
        let mut a = parse_assembly_with(file, text, read).unwrap();
        a.log = a.log.into_checked();
        format!("{a:?}")
    }

    #[test]
    fn a_remembered_parse_equals_a_fresh_one_and_any_changed_input_is_parsed_afresh() {
        let import = RefCell::new(PARAMS.to_string());
        let reads = RefCell::new(0);
        let read = |p: &Path| {
            assert_eq!(p, Path::new("params/minerva.toml"), "the import's path");
            *reads.borrow_mut() += 1;
            Ok(import.borrow().clone())
        };
        let file = Path::new("params/three-minerva-box.toml");
        let hits = || HITS.get();
        let first = format!("{:?}", remembered_assembly(file, BOX, &read).unwrap());
        assert_eq!(first, fresh(file, BOX, &read));
        assert_eq!(hits(), 0);
        // again: the remembered one, the import read again to compare
        *reads.borrow_mut() = 0;
        assert_eq!(format!("{:?}", remembered_assembly(file, BOX, &read).unwrap()), first);
        assert_eq!(hits(), 1, "a hit");
        assert_eq!(*reads.borrow(), 1, "the import is read back on a hit");
        // an edited import: parsed afresh (a memo keyed on the file's own text alone fails here)
        let edited = PARAMS.replacen("mass = { value = 460.0", "mass = { value = 455.0", 1);
        assert_ne!(edited, PARAMS, "the edit applies");
        *import.borrow_mut() = edited;
        let after_edit = format!("{:?}", remembered_assembly(file, BOX, &read).unwrap());
        assert_ne!(after_edit, first);
        assert_eq!(after_edit, fresh(file, BOX, &read));
        assert_eq!(hits(), 1, "an edited import is a miss");
        // each change of one key alone is a miss with its own result: the text, then the path
        // (also as spelled: the path names the file in the result)
        let own = Path::new("params/minerva.toml");
        let changed = PARAMS.replacen("value = 1025.0", "value = 1020.0", 1);
        for (f, t) in [
            (own, PARAMS),
            (own, changed.as_str()),
            (Path::new("elsewhere/minerva.toml"), changed.as_str()),
            (Path::new("elsewhere/./minerva.toml"), changed.as_str()),
        ] {
            let got = format!("{:?}", remembered_assembly(f, t, &read).unwrap());
            assert_eq!(got, fresh(f, t, &read), "{}", f.display());
        }
        assert_eq!(hits(), 1, "every change of a key is a miss");
        assert_ne!(fresh(own, &changed, &read), fresh(Path::new("elsewhere/minerva.toml"), &changed, &read));
        assert_ne!(fresh(own, PARAMS, &read), fresh(own, &changed, &read));
    }

    #[test]
    fn a_remembered_composition_equals_a_fresh_one_for_each_coupling_and_follows_the_assembly() {
        let read = |_: &Path| Ok(PARAMS.to_string());
        let file = Path::new("params/three-minerva-box.toml");
        let body_hits = || BODY_HITS.get();
        for round in 0..2 {
            for coupling in [Coupling::Full, Coupling::Diagonal] {
                let (a, b) = remembered_assembly_composed(file, BOX, &read, coupling).unwrap();
                let fresh = compose(a.parts.clone(), coupling).unwrap();
                assert_eq!(format!("{:?}", b.unwrap()), format!("{fresh:?}"), "{coupling:?}, round {round}");
            }
            assert_eq!(body_hits(), 2 * round, "the second round's compositions are the remembered ones");
        }
        // another parameter text: its own assembly and composition
        let own = Path::new("params/minerva.toml");
        let heavier = PARAMS.replacen("mass = { value = 460.0", "mass = { value = 470.0", 1);
        assert_ne!(heavier, PARAMS);
        for text in [PARAMS, heavier.as_str()] {
            let (a, b) = remembered_assembly_composed(own, text, &read, Coupling::Full).unwrap();
            let fresh = compose(a.parts.clone(), Coupling::Full).unwrap();
            assert_eq!(format!("{:?}", b.unwrap()), format!("{fresh:?}"));
        }
        assert_eq!(body_hits(), 2, "a new text composes afresh");
        let (_, light) = remembered_assembly_composed(own, PARAMS, &read, Coupling::Full).unwrap();
        let (_, heavy) = remembered_assembly_composed(own, &heavier, &read, Coupling::Full).unwrap();
        assert!(heavy.unwrap().mass_properties.mass > light.unwrap().mass_properties.mass + 9.0);
    }

    #[test]
    fn errors_are_not_remembered() {
        let read =
            |_: &Path| -> Result<String, ConfigError> { Err(ConfigError::new("x", "models_from", "unreadable")) };
        let file = Path::new("params/three-minerva-box.toml");
        assert!(remembered_assembly(file, BOX, &read).is_err());
        let ok = |_: &Path| Ok(PARAMS.to_string());
        assert!(remembered_assembly(file, BOX, &ok).is_ok(), "a later good read is parsed");
        assert!(remembered_assembly(file, BOX, &read).is_err(), "an import that no longer reads is an error again");
    }
}
