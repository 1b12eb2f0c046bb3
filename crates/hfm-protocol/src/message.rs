//! Messages and their body layouts (all integers little-endian).

/// Message type codes (second payload byte). Host -> board `0x01..=0x7F`, board -> host
/// `0x80..=0xFF`.
pub mod msg_type {
    /// Host -> board: [`Message::SetTorque`](super::Message::SetTorque).
    pub const SET_TORQUE: u8 = 0x01;
    /// Host -> board: [`Message::Enable`](super::Message::Enable).
    pub const ENABLE: u8 = 0x02;
    /// Host -> board: [`Message::Disable`](super::Message::Disable).
    pub const DISABLE: u8 = 0x03;
    /// Host -> board: [`Message::Heartbeat`](super::Message::Heartbeat).
    pub const HEARTBEAT: u8 = 0x04;
    /// Host -> board: [`Message::ConfigureLimits`](super::Message::ConfigureLimits).
    pub const CONFIGURE_LIMITS: u8 = 0x05;
    /// Host -> board: [`Message::SetTorquePulse`](super::Message::SetTorquePulse).
    pub const SET_TORQUE_PULSE: u8 = 0x06;
    /// Board -> host: [`Message::Ack`](super::Message::Ack).
    pub const ACK: u8 = 0x81;
    /// Board -> host: [`Message::Status`](super::Message::Status).
    pub const STATUS: u8 = 0x82;
    /// Board -> host: [`Message::Telemetry`](super::Message::Telemetry).
    pub const TELEMETRY: u8 = 0x83;
}

/// Largest message body in bytes (Telemetry, SetTorquePulse).
pub const MAX_BODY_LEN: usize = 10;

/// Result code of an [`Message::Ack`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum AckStatus {
    /// Command accepted.
    Ok = 0,
    /// Command refused because the output stage is disabled.
    RejectedDisabled = 1,
    /// Command refused because a value is outside the configured limits.
    RejectedLimit = 2,
    /// The frame was intact but its content was not understood.
    BadMessage = 3,
}

impl AckStatus {
    /// From the wire code; `None` for unknown codes.
    pub const fn from_u8(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Ok),
            1 => Some(Self::RejectedDisabled),
            2 => Some(Self::RejectedLimit),
            3 => Some(Self::BadMessage),
            _ => None,
        }
    }
}

/// Fault code of a [`Message::Status`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Fault {
    /// No fault.
    None = 0,
    /// No valid command within the watchdog period.
    Watchdog = 1,
    /// Motor current above the hardware limit.
    Overcurrent = 2,
    /// Supply voltage too low.
    Undervoltage = 3,
}

impl Fault {
    /// From the wire code; `None` for unknown codes.
    pub const fn from_u8(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::None),
            1 => Some(Self::Watchdog),
            2 => Some(Self::Overcurrent),
            3 => Some(Self::Undervoltage),
            _ => None,
        }
    }
}

/// A protocol message. Field names carry their units (`uNm` micro-newton-metre, `urad`
/// micro-radian, `mA` milli-ampere, `mV` milli-volt).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Message {
    /// Host -> board: command a motor torque. Body: `i32` µN m.
    SetTorque {
        /// Commanded torque, µN m (1e-6 N m: the rig's torques are 1e-3..1e-1 N m).
        torque_uNm: i32,
    },
    /// Host -> board: a torque impulse timed by the board: `pulse_uNm` for
    /// `width_us` microseconds from the frame's arrival, then `hold_uNm`.
    /// Body: `i32` pulse µN m, `u16` width µs, `i32` hold µN m.
    SetTorquePulse {
        /// Torque during the pulse, µN m.
        pulse_uNm: i32,
        /// Pulse length, µs (0: `hold_uNm` at once).
        width_us: u16,
        /// Torque after the pulse, µN m.
        hold_uNm: i32,
    },
    /// Host -> board: enable the output stage (torque starts at 0). Empty body.
    Enable,
    /// Host -> board: zero the torque and disable the output stage. Empty body.
    Disable,
    /// Host -> board: keep the watchdog fed without changing anything. Empty body.
    Heartbeat,
    /// Host -> board: set limits. Body: `u32` max torque µN m, `u16` watchdog ms.
    ConfigureLimits {
        /// Largest accepted `|torque_uNm|`.
        max_torque_uNm: u32,
        /// Watchdog period, ms (default 50).
        watchdog_ms: u16,
    },
    /// Board -> host: answer to a host frame. Body: `u16` acked seq, `u8` status.
    Ack {
        /// Sequence number of the host frame answered.
        acked_seq: u16,
        /// Result.
        status: AckStatus,
    },
    /// Board -> host: state. Body: `u8` enabled (0/1), `u8` fault, `u16` supply mV.
    Status {
        /// Output stage enabled.
        enabled: bool,
        /// Latched fault.
        fault: Fault,
        /// Supply voltage, mV.
        supply_mV: u16,
    },
    /// Board -> host: measurements. Body: `i32` angle urad, `i32` rate mrad/s, `i16` mA.
    Telemetry {
        /// Motor angle from the encoder, micro-radian (0 if no encoder).
        angle_urad: i32,
        /// Motor angular rate, milli-radian per second.
        rate_mrad_s: i32,
        /// Motor current, mA.
        current_mA: i16,
    },
}

/// Why a body could not be parsed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyError {
    /// The type code is not defined.
    UnknownType,
    /// The body length does not match the type.
    BadLength,
    /// A field holds an undefined value (bool not 0/1, unknown status or fault code).
    BadValue,
}

impl Message {
    /// Wire type code, see [`msg_type`].
    pub const fn type_code(&self) -> u8 {
        match self {
            Self::SetTorque { .. } => msg_type::SET_TORQUE,
            Self::Enable => msg_type::ENABLE,
            Self::Disable => msg_type::DISABLE,
            Self::Heartbeat => msg_type::HEARTBEAT,
            Self::ConfigureLimits { .. } => msg_type::CONFIGURE_LIMITS,
            Self::SetTorquePulse { .. } => msg_type::SET_TORQUE_PULSE,
            Self::Ack { .. } => msg_type::ACK,
            Self::Status { .. } => msg_type::STATUS,
            Self::Telemetry { .. } => msg_type::TELEMETRY,
        }
    }

    /// Whether the host sends this message (the board sends the others).
    pub const fn is_host_to_board(&self) -> bool {
        self.type_code() < 0x80
    }

    /// Body length of a type code, `None` if the code is undefined.
    pub const fn body_len_of(type_code: u8) -> Option<usize> {
        match type_code {
            msg_type::SET_TORQUE => Some(4),
            msg_type::ENABLE | msg_type::DISABLE | msg_type::HEARTBEAT => Some(0),
            msg_type::CONFIGURE_LIMITS => Some(6),
            msg_type::SET_TORQUE_PULSE => Some(10),
            msg_type::ACK => Some(3),
            msg_type::STATUS => Some(4),
            msg_type::TELEMETRY => Some(10),
            _ => None,
        }
    }

    /// Body length in bytes.
    pub const fn body_len(&self) -> usize {
        match Self::body_len_of(self.type_code()) {
            Some(n) => n,
            None => 0,
        }
    }

    /// Writes the body into `out[..self.body_len()]`; returns the length.
    ///
    /// # Panics
    /// If `out` is shorter than [`Self::body_len`] (never with `[u8; MAX_BODY_LEN]`).
    pub fn write_body(&self, out: &mut [u8]) -> usize {
        match *self {
            Self::SetTorque { torque_uNm } => out[..4].copy_from_slice(&torque_uNm.to_le_bytes()),
            Self::Enable | Self::Disable | Self::Heartbeat => {}
            Self::ConfigureLimits {
                max_torque_uNm,
                watchdog_ms,
            } => {
                out[..4].copy_from_slice(&max_torque_uNm.to_le_bytes());
                out[4..6].copy_from_slice(&watchdog_ms.to_le_bytes());
            }
            Self::SetTorquePulse {
                pulse_uNm,
                width_us,
                hold_uNm,
            } => {
                out[..4].copy_from_slice(&pulse_uNm.to_le_bytes());
                out[4..6].copy_from_slice(&width_us.to_le_bytes());
                out[6..10].copy_from_slice(&hold_uNm.to_le_bytes());
            }
            Self::Ack { acked_seq, status } => {
                out[..2].copy_from_slice(&acked_seq.to_le_bytes());
                out[2] = status as u8;
            }
            Self::Status {
                enabled,
                fault,
                supply_mV,
            } => {
                out[0] = u8::from(enabled);
                out[1] = fault as u8;
                out[2..4].copy_from_slice(&supply_mV.to_le_bytes());
            }
            Self::Telemetry {
                angle_urad,
                rate_mrad_s,
                current_mA,
            } => {
                out[..4].copy_from_slice(&angle_urad.to_le_bytes());
                out[4..8].copy_from_slice(&rate_mrad_s.to_le_bytes());
                out[8..10].copy_from_slice(&current_mA.to_le_bytes());
            }
        }
        self.body_len()
    }

    /// Parses a body of the given type.
    pub fn parse(type_code: u8, body: &[u8]) -> Result<Self, BodyError> {
        let len = Self::body_len_of(type_code).ok_or(BodyError::UnknownType)?;
        if body.len() != len {
            return Err(BodyError::BadLength);
        }
        let u16_at = |i: usize| u16::from_le_bytes([body[i], body[i + 1]]);
        let u32_at =
            |i: usize| u32::from_le_bytes([body[i], body[i + 1], body[i + 2], body[i + 3]]);
        Ok(match type_code {
            msg_type::SET_TORQUE => Self::SetTorque {
                torque_uNm: u32_at(0) as i32,
            },
            msg_type::ENABLE => Self::Enable,
            msg_type::DISABLE => Self::Disable,
            msg_type::HEARTBEAT => Self::Heartbeat,
            msg_type::CONFIGURE_LIMITS => Self::ConfigureLimits {
                max_torque_uNm: u32_at(0),
                watchdog_ms: u16_at(4),
            },
            msg_type::SET_TORQUE_PULSE => Self::SetTorquePulse {
                pulse_uNm: u32_at(0) as i32,
                width_us: u16_at(4),
                hold_uNm: u32_at(6) as i32,
            },
            msg_type::ACK => Self::Ack {
                acked_seq: u16_at(0),
                status: AckStatus::from_u8(body[2]).ok_or(BodyError::BadValue)?,
            },
            msg_type::STATUS => Self::Status {
                enabled: match body[0] {
                    0 => false,
                    1 => true,
                    _ => return Err(BodyError::BadValue),
                },
                fault: Fault::from_u8(body[1]).ok_or(BodyError::BadValue)?,
                supply_mV: u16_at(2),
            },
            msg_type::TELEMETRY => Self::Telemetry {
                angle_urad: u32_at(0) as i32,
                rate_mrad_s: u32_at(4) as i32,
                current_mA: u16_at(8) as i16,
            },
            _ => return Err(BodyError::UnknownType),
        })
    }
}
