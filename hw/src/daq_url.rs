//! The `--daq` argument of `fjr run`: `sim`, `udp://HOST:PORT` or
//! `quanser://CARD_TYPE/ID` (e.g. `quanser://q8_usb/0`).

use std::fmt;
use std::net::{SocketAddr, ToSocketAddrs};
use std::str::FromStr;
use std::string::{String, ToString};

/// Which backend to run, parsed from a `--daq` argument.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DaqUrl {
    /// The in-process simulated rig.
    Sim,
    /// A rig (or the rig emulator) over UDP at this address (the host name resolved).
    Udp(SocketAddr),
    /// A Quanser board through the HIL library.
    Quanser {
        /// HIL card type, e.g. `q8_usb`.
        card_type: String,
        /// Board identifier, e.g. `0`.
        card_id: String,
    },
}

impl fmt::Display for DaqUrl {
    /// The argument that names it: `sim`, `udp://127.0.0.1:9000`, `quanser://q8_usb/0`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Sim => f.write_str("sim"),
            Self::Udp(addr) => write!(f, "udp://{addr}"),
            Self::Quanser { card_type, card_id } => write!(f, "quanser://{card_type}/{card_id}"),
        }
    }
}

/// Why a `--daq` argument was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DaqUrlError {
    /// The argument.
    pub input: String,
    /// What is wrong with it.
    pub reason: String,
}

impl fmt::Display for DaqUrlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "bad --daq '{}': {} (expected sim, udp://HOST:PORT or quanser://CARD_TYPE/ID)",
            self.input, self.reason
        )
    }
}

impl std::error::Error for DaqUrlError {}

impl FromStr for DaqUrl {
    type Err = DaqUrlError;

    fn from_str(input: &str) -> Result<Self, Self::Err> {
        let error = |reason: &str| DaqUrlError {
            input: input.to_string(),
            reason: reason.to_string(),
        };
        if input == "sim" {
            return Ok(Self::Sim);
        }
        if let Some(host_port) = input.strip_prefix("udp://") {
            let mut addrs = host_port
                .to_socket_addrs()
                .map_err(|e| error(&std::format!("cannot resolve '{host_port}': {e}")))?;
            return addrs.next().map(Self::Udp).ok_or_else(|| error("the host has no address"));
        }
        if let Some(rest) = input.strip_prefix("quanser://") {
            let (card_type, card_id) = rest.split_once('/').ok_or_else(|| error("missing '/ID'"))?;
            let valid = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if !valid(card_type) || !valid(card_id) {
                return Err(error("card type and id must be non-empty letters, digits, '_' or '-'"));
            }
            return Ok(Self::Quanser {
                card_type: card_type.to_string(),
                card_id: card_id.to_string(),
            });
        }
        Err(error("unknown backend"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_three_backends() {
        assert_eq!("sim".parse(), Ok(DaqUrl::Sim));
        assert_eq!(
            "udp://127.0.0.1:9000".parse(),
            Ok(DaqUrl::Udp(SocketAddr::from(([127, 0, 0, 1], 9000))))
        );
        assert_eq!(
            "quanser://q8_usb/0".parse(),
            Ok(DaqUrl::Quanser {
                card_type: "q8_usb".into(),
                card_id: "0".into()
            })
        );
    }

    #[test]
    fn prints_as_it_parses() {
        for url in ["sim", "udp://127.0.0.1:9000", "udp://[::1]:9000", "quanser://q8_usb/0"] {
            assert_eq!(url.parse::<DaqUrl>().unwrap().to_string(), url);
        }
    }

    #[test]
    fn refuses_bad_input_with_a_reason() {
        for bad in ["", "udp://", "udp://127.0.0.1", "quanser://q8_usb", "quanser:///0", "tcp://x:1", "quanser://a/b/c"] {
            let e = bad.parse::<DaqUrl>().unwrap_err();
            assert!(e.to_string().contains("expected sim"), "{e}");
        }
    }
}
