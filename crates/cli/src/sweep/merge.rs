//! `dnmm sweep merge`: joins the parts of a sharded sweep into the summary one machine would
//! have written. Every part must carry the same header and sweep fingerprint, and every run of
//! the sweep must appear in exactly one part; anything else is refused (exit 2) before the
//! output is created, so a bad merge never replaces a good file.

use super::LEAD;
use crate::args::MergeArgs;
use crate::exit::{Failure, input, runtime};
use anyhow::{Context as _, anyhow};
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// One CSV record: its first line number, its text as written (line end included) and its
/// fields, unquoted.
struct Record<'a> {
    line: usize,
    raw: &'a str,
    fields: Vec<String>,
}

/// Splits CSV text into records; a quoted field may hold commas, quotes (doubled) and line
/// ends. A last record without its line end is returned with `raw` not ending in `\n`.
fn records(text: &str) -> Vec<Record<'_>> {
    let mut out = Vec::new();
    let (mut start, mut line, mut start_line) = (0usize, 1usize, 1usize);
    let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek().is_some_and(|&(_, n)| n == '"') => {
                field.push('"');
                chars.next();
            }
            (_, '"') => quoted = !quoted,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, '\n') => {
                // A part edited on Windows ends its lines with \r\n.
                if field.ends_with('\r') {
                    field.pop();
                }
                fields.push(std::mem::take(&mut field));
                out.push(Record {
                    line: start_line,
                    raw: &text[start..=i],
                    fields: std::mem::take(&mut fields),
                });
                start = i + 1;
                line += 1;
                start_line = line;
            }
            (_, c) => {
                line += usize::from(c == '\n');
                field.push(c);
            }
        }
    }
    if start < text.len() {
        fields.push(field);
        out.push(Record {
            line: start_line,
            raw: &text[start..],
            fields,
        });
    }
    out
}

/// What one part says about itself.
struct Part {
    path: PathBuf,
    /// The header's fields, and its line as written (with a `\n` line end).
    header: Vec<String>,
    header_line: String,
    /// The sweep's fingerprint and number of runs, from its first row (none if it has none).
    sweep: Option<(String, usize)>,
    /// Per run index, its rows in the part's order.
    runs: BTreeMap<usize, Vec<PartRow>>,
}

/// One row of a part.
struct PartRow {
    /// As written, with a `\n` line end.
    line: String,
    engine: String,
    /// A run that could not start: its one row has no engine.
    failed: bool,
}

fn read_part(path: &Path) -> Result<Part, anyhow::Error> {
    let name = path.display();
    let text = std::fs::read_to_string(path).with_context(|| format!("{name}: cannot read"))?;
    let recs = records(&text);
    let Some(head) = recs.first() else {
        return Err(anyhow!("{name}: the file is empty, not a sweep summary"));
    };
    if head.fields.len() < LEAD.len() || head.fields[..LEAD.len()] != LEAD {
        return Err(anyhow!(
            "{name}: not a dnmm sweep summary (its header does not start with {})",
            LEAD.join(",")
        ));
    }
    let width = head.fields.len();
    let column = |name: &str| head.fields.iter().position(|f| f == name);
    let (engine, status) = (column("engine"), column("status"));
    let mut part = Part {
        path: path.to_owned(),
        header: head.fields.clone(),
        header_line: format!("{}\n", head.raw.trim_end_matches(['\r', '\n'])),
        sweep: None,
        runs: BTreeMap::new(),
    };
    // Blank lines at the end (an editor's) are not rows.
    let last = recs
        .iter()
        .rposition(|r| !r.raw.trim().is_empty())
        .unwrap_or(0);
    let mut last_run = None;
    for r in &recs[1..=last] {
        let at = |what: String| anyhow!("{name} line {}: {what}", r.line);
        if r.raw.trim().is_empty() {
            return Err(at("an empty line among the rows".to_owned()));
        }
        if !r.raw.ends_with('\n') {
            return Err(at(
                "the row is cut short (no line end): the part was not finished".to_owned(),
            ));
        }
        if r.fields.len() != width {
            return Err(at(format!(
                "{} fields where the header has {width}",
                r.fields.len()
            )));
        }
        let run: usize = r.fields[0]
            .parse()
            .map_err(|_| at(format!("run `{}` is not an index", r.fields[0])))?;
        let total: usize = r.fields[2]
            .parse()
            .map_err(|_| at(format!("sweep_runs `{}` is not a number", r.fields[2])))?;
        let sweep = (r.fields[1].clone(), total);
        match &part.sweep {
            None => part.sweep = Some(sweep),
            Some(first) if *first != sweep => {
                return Err(at(format!(
                    "sweep {} of {} runs, where the part's first row says sweep {} of {} runs",
                    sweep.0, sweep.1, first.0, first.1
                )));
            }
            Some(_) => {}
        }
        if run >= total {
            return Err(at(format!("run {run} is outside the sweep's {total} runs")));
        }
        let engine_of = engine.map_or_else(String::new, |e| r.fields[e].clone());
        // A run's rows are adjacent, one per engine.
        if let Some(rows) = part.runs.get(&run) {
            if last_run != Some(run) {
                return Err(at(format!("run {run} is duplicated")));
            }
            if rows.iter().any(|row| row.engine == engine_of) {
                return Err(at(format!(
                    "run {run} is duplicated (engine `{engine_of}`)"
                )));
            }
        }
        last_run = Some(run);
        let line = r
            .raw
            .strip_suffix("\r\n")
            .map_or_else(|| r.raw.to_owned(), |l| format!("{l}\n"));
        part.runs.entry(run).or_default().push(PartRow {
            line,
            engine: engine_of,
            failed: status.is_some_and(|s| r.fields[s] == "failed"),
        });
    }
    Ok(part)
}

/// Lists at most ten of `n` indices, then how many in all.
fn some(indices: &[usize], n: usize) -> String {
    let shown: Vec<String> = indices.iter().take(10).map(usize::to_string).collect();
    if n > 10 {
        format!("{} … ({n} in all)", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

/// Checks the parts against each other and returns the merged text.
fn merged(parts: &[Part]) -> Result<String, anyhow::Error> {
    let Some(first) = parts.first() else {
        return Err(anyhow!("no part to merge"));
    };
    for p in &parts[1..] {
        if p.header != first.header {
            let at = first
                .header
                .iter()
                .zip(&p.header)
                .position(|(a, b)| a != b)
                .unwrap_or(first.header.len().min(p.header.len()));
            let col = |h: &[String]| h.get(at).map_or("(none)".to_owned(), |c| format!("`{c}`"));
            return Err(anyhow!(
                "{} and {} are parts of different sweeps: their headers differ at column {} \
                 ({} against {})",
                first.path.display(),
                p.path.display(),
                at + 1,
                col(&first.header),
                col(&p.header)
            ));
        }
    }
    let mut sweep: Option<(&Part, &(String, usize))> = None;
    for p in parts {
        let Some(s) = &p.sweep else { continue };
        match sweep {
            None => sweep = Some((p, s)),
            Some((q, t)) if t != s => {
                return Err(anyhow!(
                    "{} and {} are parts of different sweeps: sweep {} of {} runs against \
                     sweep {} of {} runs",
                    q.path.display(),
                    p.path.display(),
                    t.0,
                    t.1,
                    s.0,
                    s.1
                ));
            }
            Some(_) => {}
        }
    }
    let Some((_, (_, total))) = sweep else {
        return Err(anyhow!("the parts hold no row: nothing to merge"));
    };
    let mut owner: BTreeMap<usize, &Part> = BTreeMap::new();
    for p in parts {
        for run in p.runs.keys() {
            if let Some(q) = owner.insert(*run, p) {
                return Err(anyhow!(
                    "run {run} is duplicated: it is in {} and in {}",
                    q.path.display(),
                    p.path.display()
                ));
            }
        }
    }
    // Every index in `owner` is below `total` (checked per row), so this counts the missing.
    let n_missing = total - owner.len();
    if n_missing > 0 {
        let missing: Vec<usize> = (0..*total)
            .filter(|k| !owner.contains_key(k))
            .take(11)
            .collect();
        return Err(anyhow!(
            "the parts miss {n_missing} of the sweep's {total} runs: {}",
            some(&missing, n_missing)
        ));
    }
    // Every run that did not fail has one row per engine of the sweep.
    let mut engines: Option<(usize, Vec<&str>)> = None;
    for (run, p) in &owner {
        let rows = &p.runs[run];
        if rows.iter().any(|r| r.failed) {
            if rows.len() != 1 {
                return Err(anyhow!(
                    "{}: run {run} is failed and has other rows",
                    p.path.display()
                ));
            }
            continue;
        }
        let list: Vec<&str> = rows.iter().map(|r| r.engine.as_str()).collect();
        match &engines {
            None => engines = Some((*run, list)),
            Some((first_run, want)) if *want != list => {
                return Err(anyhow!(
                    "{}: run {run} has rows for [{}] where run {first_run} has [{}]: a row is \
                     missing or extra",
                    p.path.display(),
                    list.join(", "),
                    want.join(", ")
                ));
            }
            Some(_) => {}
        }
    }
    let mut text = first.header_line.clone();
    for (run, p) in owner {
        for row in &p.runs[&run] {
            text.push_str(&row.line);
        }
    }
    Ok(text)
}

/// Where `path` is, with `.` and `..` and links resolved as far as the file system allows (a
/// file that does not exist yet resolves through its folder).
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.map_or_else(|| Path::new(".").canonicalize(), Path::canonicalize);
    match (dir, path.file_name()) {
        (Ok(d), Some(f)) => d.join(f),
        _ => path.to_owned(),
    }
}

/// Runs `dnmm sweep merge`.
pub fn merge(args: &MergeArgs) -> Result<ExitCode, Failure> {
    let out = resolved(&args.out);
    if args.parts.iter().any(|p| resolved(p) == out) {
        return Err(input(anyhow!(
            "--out {}: it is one of the parts; write the merge to another file",
            args.out.display()
        )));
    }
    let parts: Vec<Part> = args
        .parts
        .iter()
        .map(|p| read_part(p))
        .collect::<Result<_, _>>()
        .map_err(input)?;
    let text = merged(&parts).map_err(input)?;
    let rows: usize = parts
        .iter()
        .flat_map(|p| p.runs.values())
        .map(Vec::len)
        .sum();
    // Written beside the target and renamed: a merge that fails leaves no half file.
    let name = out
        .file_name()
        .map_or_else(|| "merge".into(), |f| f.to_string_lossy().into_owned());
    let partial = out.with_file_name(format!(".{name}.partial"));
    std::fs::File::create(&partial)
        .and_then(|mut f| f.write_all(text.as_bytes()).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&partial, &out))
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&partial);
        })
        .with_context(|| format!("--out {}: cannot write", args.out.display()))
        .map_err(runtime)?;
    if !args.quiet {
        println!(
            "merged {} part(s): {rows} row(s) of {} run(s) into {}",
            parts.len(),
            parts.iter().map(|p| p.runs.len()).sum::<usize>(),
            args.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn quoted_fields_keep_commas_quotes_and_line_ends() {
        let text = "a,b\n1,\"x, \"\"y\"\"\nz\"\n2,w";
        let r = records(text);
        assert_eq!(r.len(), 3);
        assert_eq!(r[1].fields, ["1", "x, \"y\"\nz"]);
        assert_eq!(r[1].raw, "1,\"x, \"\"y\"\"\nz\"\n");
        assert_eq!((r[2].line, r[2].raw), (4, "2,w"));
    }
}
