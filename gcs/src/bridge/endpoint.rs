//! MAVLink endpoints written as MAVProxy and mavlink-router write them (SPEC §10):
//! `udpout:HOST:PORT`, `udpin:HOST:PORT`, `tcpin:HOST:PORT`.

use std::fmt;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, ToSocketAddrs};
use std::str::FromStr;

/// How the station meets its MAVLink peer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Send to a ground station listening at the address (QGroundControl on 14550);
    /// take datagrams only from that address.
    UdpOut,
    /// Listen at the address; answer whoever last sent a valid MAVLink message.
    UdpIn,
    /// Listen for TCP clients at the address; every client gets the telemetry.
    TcpIn,
}

impl Mode {
    pub const fn scheme(self) -> &'static str {
        match self {
            Mode::UdpOut => "udpout",
            Mode::UdpIn => "udpin",
            Mode::TcpIn => "tcpin",
        }
    }
}

/// One `--mavlink` endpoint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    pub mode: Mode,
    /// udpout: the peer; udpin and tcpin: where the station listens.
    pub addr: SocketAddr,
}

/// Where a host is left out (`udpin:14550`, `udpin::14550`), the station listens on
/// loopback only: another address has to be asked for by name.
pub const DEFAULT_HOST: IpAddr = IpAddr::V4(Ipv4Addr::LOCALHOST);

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EndpointError {
    #[error(
        "'{0}': the endpoint must start with udpout:, udpin: or tcpin: (as in udpout:127.0.0.1:14550)"
    )]
    Scheme(String),
    #[error("'{0}': no port (write it as {1}:HOST:PORT)")]
    NoPort(String, &'static str),
    #[error("'{0}': the port must be a number from 1 to 65535")]
    Port(String),
    #[error("'{0}': udpout needs the host to send to (as in udpout:127.0.0.1:14550)")]
    NoHost(String),
    #[error("'{0}': cannot resolve the host '{1}'")]
    Host(String, String),
}

impl FromStr for Endpoint {
    type Err = EndpointError;

    fn from_str(text: &str) -> Result<Endpoint, EndpointError> {
        let text = text.trim();
        let (scheme, rest) = text
            .split_once(':')
            .ok_or_else(|| EndpointError::Scheme(text.to_owned()))?;
        let mode = match scheme.to_ascii_lowercase().as_str() {
            "udpout" | "udp-out" => Mode::UdpOut,
            "udpin" | "udp" | "udp-in" => Mode::UdpIn,
            "tcpin" | "tcp-in" => Mode::TcpIn,
            _ => return Err(EndpointError::Scheme(text.to_owned())),
        };
        // HOST:PORT, :PORT or PORT; an IPv6 host in brackets keeps its colons.
        let (host, port) = match rest.rsplit_once(':') {
            Some((h, p)) => (h.trim_start_matches('[').trim_end_matches(']'), p),
            None => ("", rest),
        };
        if port.is_empty() {
            return Err(EndpointError::NoPort(text.to_owned(), mode.scheme()));
        }
        let port: u16 = port
            .parse()
            .ok()
            .filter(|p| *p != 0)
            .ok_or_else(|| EndpointError::Port(text.to_owned()))?;
        let ip = if host.is_empty() {
            if mode == Mode::UdpOut {
                return Err(EndpointError::NoHost(text.to_owned()));
            }
            DEFAULT_HOST
        } else if let Ok(ip) = host.parse::<IpAddr>() {
            ip
        } else {
            // A name: the first IPv4 address it resolves to, else the first at all.
            let addrs: Vec<SocketAddr> = (host, port)
                .to_socket_addrs()
                .map_err(|_| EndpointError::Host(text.to_owned(), host.to_owned()))?
                .collect();
            addrs
                .iter()
                .find(|a| a.is_ipv4())
                .or(addrs.first())
                .map(|a| a.ip())
                .ok_or_else(|| EndpointError::Host(text.to_owned(), host.to_owned()))?
        };
        Ok(Endpoint {
            mode,
            addr: SocketAddr::new(ip, port),
        })
    }
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.mode.scheme(), self.addr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ep(s: &str) -> Result<Endpoint, EndpointError> {
        s.parse()
    }

    #[test]
    fn the_three_forms_parse_as_mavproxy_writes_them() {
        let e = ep("udpout:127.0.0.1:14550").unwrap();
        assert_eq!(
            (e.mode, e.addr.to_string()),
            (Mode::UdpOut, "127.0.0.1:14550".into())
        );
        let e = ep("udpin:0.0.0.0:14551").unwrap();
        assert_eq!(
            (e.mode, e.addr.to_string()),
            (Mode::UdpIn, "0.0.0.0:14551".into())
        );
        let e = ep("tcpin:127.0.0.1:5760").unwrap();
        assert_eq!(e.mode, Mode::TcpIn);
        assert_eq!(e.to_string(), "tcpin:127.0.0.1:5760");
        assert_eq!(
            ep("udpout:localhost:14550").unwrap().addr.ip(),
            DEFAULT_HOST
        );
        assert_eq!(
            ep("udpin:[::1]:14550").unwrap().addr.to_string(),
            "[::1]:14550"
        );
    }

    #[test]
    fn a_left_out_host_listens_on_loopback_only() {
        for s in ["udpin:14550", "udpin::14550", "tcpin::5760"] {
            assert_eq!(ep(s).unwrap().addr.ip(), DEFAULT_HOST, "{s}");
        }
        assert_eq!(
            ep("udpout::14550"),
            Err(EndpointError::NoHost("udpout::14550".into()))
        );
    }

    #[test]
    fn bad_endpoints_say_what_is_wrong() {
        assert!(matches!(ep("14550"), Err(EndpointError::Scheme(_))));
        assert!(matches!(
            ep("serial:/dev/ttyUSB0"),
            Err(EndpointError::Scheme(_))
        ));
        assert!(matches!(
            ep("udpout:127.0.0.1:"),
            Err(EndpointError::NoPort(..))
        ));
        assert!(matches!(
            ep("udpout:127.0.0.1:0"),
            Err(EndpointError::Port(_))
        ));
        assert!(matches!(
            ep("udpout:127.0.0.1:99999"),
            Err(EndpointError::Port(_))
        ));
        assert!(matches!(ep("udpin:x:y"), Err(EndpointError::Port(_))));
        assert!(matches!(
            ep("udpout:no-such-host.invalid:14550"),
            Err(EndpointError::Host(..))
        ));
        let msg = ep("14550").unwrap_err().to_string();
        assert!(msg.contains("udpout:127.0.0.1:14550"), "{msg}");
    }
}
