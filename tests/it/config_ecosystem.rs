//! The configuration keys of #5: accepted in every documented form, refused
//! with a message naming the key otherwise.

use headingd::config::{self, validate::validate, Overrides};
use headingd_core::protocol::{Protocol, ProtocolSetting};

fn load(text: &str) -> Result<headingd::config::Config, String> {
    let raw = config::parse(text, "t.toml").map_err(|e| e.0)?;
    validate(&raw).map_err(|e| e.0)
}

#[test]
fn every_documented_form_is_accepted() {
    let c = load(
        "[device]\nbaud = \"auto\"\nprotocol = \"auto\"\nmounting = \"y-forward,z-up\"\n\
         [output]\nnmea_tcp = \"127.0.0.1:10110\"\nnmea_rate_hz = 5\n\
         [location]\nlat = 45.75\nlon = 126.63\nalt_m = 150\n\
         [capture]\ndir = \"/tmp/cap\"\nmax_file_bytes = 65536\nmax_files = 2\n",
    )
    .unwrap();
    assert!(c.baud_auto);
    assert_eq!(c.core.protocol, ProtocolSetting::Auto);
    assert!(!c.core.mounting.is_identity());
    let n = c.nmea.unwrap();
    assert_eq!(n.tcp.unwrap().port(), 10110);
    assert_eq!(n.encoder.rate_hz, 5.0);
    assert!(n.encoder.declination_known, "a location makes HDT true");
    assert_eq!(c.core.location.unwrap().lat_deg, 45.75);
    assert!(!c.core.declination_set);
    assert_eq!(c.capture.unwrap().max_files, 2);
    assert!(
        c.witmotion_setup.commands().is_empty(),
        "nothing to send unless set"
    );
    let c = load("[device]\nbaud = \"auto\"\n[witmotion]\nset_baud = 115200\nset_rate_hz = 50\n")
        .unwrap();
    assert_eq!(c.witmotion_setup.commands().len(), 4);
    for p in Protocol::ALL {
        let c = load(&format!("[device]\nprotocol = \"{}\"\n", p.name())).unwrap();
        assert_eq!(c.core.protocol, ProtocolSetting::Fixed(p));
    }
    let c = load("[device]\nmounting = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]\n").unwrap();
    assert_eq!(
        c.core.mounting,
        headingd_core::mounting::Mounting::from_named("y-forward,z-up").unwrap()
    );
    // off unless configured; without a location or declination HDT is not true
    let c = load("").unwrap();
    assert!(c.nmea.is_none() && c.capture.is_none() && c.core.location.is_none());
    let c = load("[output]\nnmea_tcp = \"127.0.0.1:10110\"\n").unwrap();
    assert!(!c.nmea.unwrap().encoder.declination_known);
    let c = load("[output]\nnmea_tcp = \"127.0.0.1:10110\"\n[heading]\ndeclination_deg = -11.4\n")
        .unwrap();
    assert!(c.nmea.unwrap().encoder.declination_known);
}

#[test]
fn bad_values_are_refused_naming_the_key() {
    for (text, key) in [
        ("[device]\nbaud = \"fast\"\n", "baud"),
        ("[device]\nprotocol = \"nmea\"\n", "protocol"),
        (
            "[device]\nmounting = \"x-forward,x-up\"\n",
            "device.mounting",
        ),
        ("[device]\nmounting = \"sideways\"\n", "device.mounting"),
        (
            "[device]\nmounting = [[1, 0, 0], [0, -1, 0], [0, 0, 1]]\n",
            "device.mounting",
        ),
        ("[device]\nmounting = [[1, 0], [0, 1]]\n", "device.mounting"),
        ("[device]\nmounting = 7\n", "mounting"),
        ("[output]\nnmea_tcp = \"port 10110\"\n", "output.nmea_tcp"),
        ("[output]\nnmea_rate_hz = 0\n", "output.nmea_rate_hz"),
        ("[location]\nlat = 45.75\n", "location.lat"),
        ("[location]\nlat = 95\nlon = 0\n", "location.lat"),
        ("[location]\nlat = 0\nlon = 200\n", "location.lon"),
        ("[location]\nlattitude = 1\n", "lattitude"),
        ("[capture]\nmax_file_bytes = 10\n", "capture.max_file_bytes"),
        ("[capture]\nmax_files = 0\n", "capture.max_files"),
        ("[witmotion]\nset_rate_hz = 7\n", "witmotion.set_rate_hz"),
        (
            "[witmotion]\nset_content = [\"magnet\"]\n",
            "witmotion.set_content",
        ),
        (
            "[device]\nbaud = \"auto\"\n[witmotion]\nset_baud = 1234\n",
            "witmotion.set_baud",
        ),
        ("[witmotion]\nset_baud = 115200\n", "witmotion.set_baud"),
        (
            "[device]\nprotocol = \"vectornav\"\n[witmotion]\nset_rate_hz = 10\n",
            "device.protocol",
        ),
    ] {
        let e = load(text)
            .err()
            .unwrap_or_else(|| panic!("accepted {text:?}"));
        assert!(
            e.contains(key),
            "{text:?}: message does not name {key}: {e}"
        );
    }
}

#[test]
fn flags_override_the_file() {
    let d = headingd::harness::TempDir::new("cfg-eco").unwrap();
    let f = d.0.join("c.toml");
    std::fs::write(&f, "[location]\nlat = 10\nlon = 20\n").unwrap();
    let c = config::load(
        Some(&f),
        &Overrides {
            nmea_tcp: Some("127.0.0.1:10111".into()),
            lat: Some(-33.87),
            lon: Some(151.21),
            ..Overrides::default()
        },
    )
    .unwrap();
    assert_eq!(c.nmea.unwrap().tcp.unwrap().port(), 10111);
    let l = c.core.location.unwrap();
    assert_eq!((l.lat_deg, l.lon_deg), (-33.87, 151.21));
}
