//! The flags of how `hfm identify` reads its recordings: the torque of
//! each, the CSV columns and unit, the tip and base-plate markers.

use super::DEFAULT_MARKER;
use crate::args::{parse_list, List};
use clap::{Args, ValueEnum};
use hfm_io::CsvOptions;

/// Length unit of CSV recordings, as `--units` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UnitsArg {
    /// Metres
    M,
    /// Millimetres
    Mm,
}

/// How the recordings are read: their torques, the CSV columns and unit,
/// the tip and base-plate markers.
#[derive(Debug, Clone, Args)]
pub struct ReadingArgs {
    /// Known constant motor torque of each recording, N m (positive:
    /// counter-clockwise): one value for all or one per recording, in order.
    /// Not for rig records (`hfm rig run --record`), which carry their
    /// commands
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with = "torque_column", help_heading = "Torque")]
    pub torque: Option<List>,

    /// Take each recording's torque (N m, held from sample to sample) from
    /// this column of its CSV file instead; the onsets are then not fitted
    #[arg(long, value_name = "NAME", help_heading = "Torque")]
    pub torque_column: Option<String>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Time column of CSV recordings (s) [default: {}]",
                         CsvOptions::default().time))]
    pub time_column: Option<String>,

    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        help_heading = "Recordings",
        help = "Frame rate of CSV recordings, Hz: required without a time column, checked \
                  against it otherwise"
    )]
    pub rate: Option<f64>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Marker x column of CSV recordings [default: {}]",
                         CsvOptions::default().x))]
    pub x_column: Option<String>,

    #[arg(long, value_name = "NAME", help_heading = "Recordings",
          help = format!("Marker y column of CSV recordings [default: {}]",
                         CsvOptions::default().y))]
    pub y_column: Option<String>,

    /// Length unit of CSV recordings (C3D files carry their own) [default: m]
    #[arg(long, value_enum, value_name = "UNIT", help_heading = "Recordings")]
    pub units: Option<UnitsArg>,

    #[arg(long, value_name = "LABEL", help_heading = "Recordings",
          help = format!("The chain's tip marker: a C3D point label (Vicon's Subject:LABEL \
                          matches too) or, in a multi-marker CSV, the LABEL of LABEL_x, LABEL_y \
                          columns; the --x-column/--y-column pair is labelled {DEFAULT_MARKER} \
                          [default: {DEFAULT_MARKER}]"))]
    pub marker: Option<String>,

    /// The three base-plate markers' labels in the order BASE1 (on the motor
    /// axis), BASE2 (on the model's +x axis), BASE3 (on its +y side), e.g.
    /// BASE1,BASE2,BASE3: they give the start value of the fitted frame
    #[arg(
        long,
        value_name = "B1,B2,B3",
        value_delimiter = ',',
        conflicts_with = "fix_frame",
        help_heading = "Recordings"
    )]
    pub base_markers: Option<Vec<String>>,
}

impl ReadingArgs {
    /// How the recordings' CSV files are read: the flags over hfm-io's defaults.
    pub fn csv_options(&self) -> hfm_io::CsvOptions {
        let d = hfm_io::CsvOptions::default();
        hfm_io::CsvOptions {
            time: self.time_column.clone().unwrap_or(d.time),
            rate: self.rate,
            x: self.x_column.clone().unwrap_or(d.x),
            y: self.y_column.clone().unwrap_or(d.y),
            z: d.z,
            torque: self.torque_column.clone(),
            label: DEFAULT_MARKER.into(),
            units: match self.units {
                Some(UnitsArg::Mm) => hfm_io::Units::Millimetres,
                _ => hfm_io::Units::Metres,
            },
            ..d
        }
    }
}
