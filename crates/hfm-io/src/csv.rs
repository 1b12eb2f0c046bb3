//! CSV output of a run, written while it runs.
//!
//! Columns: `t,x,y,r,phi,theta_1..theta_N,omega_1..omega_N,tau,energy`:
//! time (s), TCP position (m), TCP radius (m), TCP polar angle swept since the
//! start (rad, [`Sample::phi`]), absolute link angles (rad), rates (rad/s),
//! motor torque (N m) and kinetic energy (J, [`Sample::energy`]); for a
//! chain among pegs two more, `contacts,max_normal_force`: how many link-peg
//! pairs touch and the largest normal force (N). Floats are written in
//! shortest round-trip form, so nothing is lost in the text.

use hfm_core::extensible::{ExtensibleChain, ExtensibleSample};
use hfm_core::{Chain, Sample};
use std::fmt::Write as _;
use std::io::{self, Write};

/// The header line (without the newline) of a chain of `links` links.
pub fn csv_header(links: usize) -> String {
    let mut h = String::from("t,x,y,r,phi");
    for prefix in ["theta", "omega"] {
        for k in 1..=links {
            let _ = write!(h, ",{prefix}_{k}");
        }
    }
    h.push_str(",tau,energy");
    h
}

/// The header of a chain of `links` extensible links
/// ([`hfm_core::extensible`]): `t,x,y,r,phi,theta_1..N,s_1..N,omega_1..N,
/// sdot_1..N,tau,energy`, the extensions `s` in m and their rates in m/s.
pub fn csv_header_extensible(links: usize) -> String {
    let mut h = String::from("t,x,y,r,phi");
    for prefix in ["theta", "s", "omega", "sdot"] {
        for k in 1..=links {
            let _ = write!(h, ",{prefix}_{k}");
        }
    }
    h.push_str(",tau,energy");
    h
}

/// The header of a chain among pegs: [`csv_header`] and the contact columns.
pub fn csv_header_with_contacts(links: usize) -> String {
    csv_header(links) + ",contacts,max_normal_force"
}

pub use hfm_core::text::format_f64;

fn push_f64(s: &mut String, v: f64) {
    let _ = hfm_core::text::write_f64(s, v);
}

/// Streams samples as CSV rows.
///
/// It is meant to be fed from the sink closure of [`hfm_core::run`], which
/// cannot fail: the first write error is kept, later rows are dropped, and
/// [`CsvWriter::finish`] reports it.
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    out: W,
    links: usize,
    contacts: bool,
    line: String,
    rows: u64,
    error: Option<io::Error>,
}

impl<W: Write> CsvWriter<W> {
    /// Write the header of a chain of `links` links to `out`.
    pub fn new(out: W, links: usize) -> Self {
        Self::with_columns(out, links, false)
    }

    /// Write the header of a chain of `links` links among pegs (the contact
    /// columns too) to `out`.
    pub fn with_contacts(out: W, links: usize) -> Self {
        Self::with_columns(out, links, true)
    }

    /// Write the header of a chain of `links` extensible links to `out`
    /// ([`csv_header_extensible`]; rows by [`CsvWriter::push_extensible`]).
    pub fn extensible(out: W, links: usize) -> Self {
        Self::with_header(out, links, false, csv_header_extensible(links))
    }

    fn with_columns(out: W, links: usize, contacts: bool) -> Self {
        let header = if contacts {
            csv_header_with_contacts(links)
        } else {
            csv_header(links)
        };
        Self::with_header(out, links, contacts, header)
    }

    fn with_header(out: W, links: usize, contacts: bool, header: String) -> Self {
        let mut w = Self {
            out,
            links,
            contacts,
            line: header,
            rows: 0,
            error: None,
        };
        w.line.push('\n');
        w.flush_line();
        w
    }

    /// Append the row of one sample.
    pub fn push(&mut self, chain: &Chain, sample: &Sample) {
        if self.error.is_some() {
            return;
        }
        if chain.links() != self.links || sample.y.len() != 2 * self.links {
            self.error = Some(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "a sample of a {}-link chain ({} state entries) in a CSV of {} links",
                    chain.links(),
                    sample.y.len(),
                    self.links
                ),
            ));
            return;
        }
        let [x, y] = sample.tcp(chain);
        self.start_row(
            [sample.t, x, y, x.hypot(y), sample.phi]
                .into_iter()
                .chain(sample.y.iter().copied())
                .chain([sample.torque, sample.energy(chain)]),
        );
        let l = &mut self.line;
        if self.contacts {
            let c = sample.contact.unwrap_or_default();
            let _ = write!(l, ",{}", c.contacts);
            l.push(',');
            push_f64(l, c.max_force);
        }
        l.push('\n');
        self.flush_line();
        self.rows += 1;
    }

    /// Append the row of one sample of an extensible chain.
    pub fn push_extensible(&mut self, ext: &ExtensibleChain, sample: &ExtensibleSample) {
        if self.error.is_some() {
            return;
        }
        if ext.links() != self.links || sample.y.len() != 4 * self.links {
            self.error = Some(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "a sample of {} state entries in a CSV of {} extensible links",
                    sample.y.len(),
                    self.links
                ),
            ));
            return;
        }
        let [x, y] = sample.tcp(ext);
        self.start_row(
            [sample.t, x, y, x.hypot(y), sample.phi]
                .into_iter()
                .chain(sample.y.iter().copied())
                .chain([sample.torque, sample.energy(ext)]),
        );
        self.line.push('\n');
        self.flush_line();
        self.rows += 1;
    }

    /// The line of `values`, comma-separated, without its newline.
    fn start_row(&mut self, values: impl Iterator<Item = f64>) {
        let l = &mut self.line;
        l.clear();
        for v in values {
            if !l.is_empty() {
                l.push(',');
            }
            push_f64(l, v);
        }
    }

    fn flush_line(&mut self) {
        if let Err(e) = self.out.write_all(self.line.as_bytes()) {
            self.error = Some(e);
        }
    }

    /// Rows written so far (not counting the header).
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The first write error, if any.
    pub fn error(&self) -> Option<&io::Error> {
        self.error.as_ref()
    }

    /// Flush and return the writer, or the first error.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hfm_core::{run, Scenario, Stop};

    #[test]
    fn header_names_every_column() {
        assert_eq!(
            csv_header(3),
            "t,x,y,r,phi,theta_1,theta_2,theta_3,omega_1,omega_2,omega_3,tau,energy"
        );
        assert_eq!(csv_header(1), "t,x,y,r,phi,theta_1,omega_1,tau,energy");
    }

    #[test]
    fn floats_round_trip() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -0.18,
            1e-5,
            9.99e-6,
            1.5e-11,
            1e16,
            123.456,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ] {
            let s = format_f64(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        assert_eq!(format_f64(0.001), "0.001");
        assert_eq!(format_f64(1.5e-11), "1.5e-11");
        assert_eq!(format_f64(-0.05), "-0.05");
    }

    #[test]
    fn rows_carry_the_sample_values() {
        let scenario = Scenario {
            stop: Stop::Duration { duration: 0.01 },
            sample_interval: 0.005,
            ..Default::default()
        };
        let mut w = CsvWriter::new(Vec::new(), 3);
        let mut expect = Vec::new();
        run(&scenario, |chain, s| {
            w.push(chain, s);
            let p = s.tcp(chain);
            expect.push((s.t, p, s.phi, s.y.to_vec(), s.energy(chain)));
        })
        .unwrap();
        assert_eq!(w.rows(), 3);
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[0], csv_header(3));
        for (line, (t, p, phi, y, e)) in lines[1..].iter().zip(&expect) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), 13);
            assert_eq!(v[0], *t);
            assert_eq!([v[1], v[2]], *p);
            assert_eq!(v[3], p[0].hypot(p[1]));
            assert_eq!(v[4], *phi);
            assert_eq!(&v[5..11], y.as_slice());
            assert_eq!(v[11], 0.05);
            assert_eq!(v[12], *e);
        }
        // At the start the chain lies straight along -y, at rest.
        assert_eq!(&lines[1][..14], "0,0,-0.18,0.18");
    }

    #[derive(Debug)]
    struct Failing;
    impl Write for Failing {
        fn write(&mut self, _: &[u8]) -> io::Result<usize> {
            Err(io::Error::new(io::ErrorKind::BrokenPipe, "closed"))
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn first_error_is_kept() {
        let w = CsvWriter::new(Failing, 2);
        assert_eq!(w.error().unwrap().kind(), io::ErrorKind::BrokenPipe);
        assert_eq!(w.finish().unwrap_err().kind(), io::ErrorKind::BrokenPipe);
    }
}
