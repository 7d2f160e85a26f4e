//! GNSS height, velocity and accuracy channels (`alt`, `vel_e`, `vel_n`, `vel_u`,
//! `alt_std`, `vel_std`, `gps_fix`) from each source, read back exactly: NMEA GGA altitude
//! with and without the geoid separation, an MCAP with NavSatFix and TwistStamped /
//! TwistWithCovarianceStamped topics written with the ingest layer's own ROS 2 types, and
//! CSV columns by mapping, with an accuracy column and an implausible height.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use seakeep::ingest::nmea::checksum;
use seakeep::ingest::ros2::{
    self, Header, NavSatFix, NavSatStatus, Time, Twist, TwistStamped, TwistWithCovariance,
    TwistWithCovarianceStamped, Vector3,
};
use seakeep::ingest::{FindingKind, TrialSpec, load};

const T0_S: i32 = 1_780_308_000;

fn dir(name: &str) -> PathBuf {
    crate::common::scratch("ingest-gnss", name)
}

fn trial(dir: &Path, name: &str, body: &str) -> TrialSpec {
    crate::common::trial_at(dir, name, body)
}

fn sentence(body: &str) -> String {
    format!("${body}*{:02X}\r\n", checksum(body))
}

/// Five 1 Hz RTK fixes: GGA (quality 4, altitude and geoid separation) and RMC; the boat
/// moves (the longitude advances: a fix repeated at 10 kn would be a stuck receiver).
fn nmea_log(with_separation: bool) -> (String, Vec<f64>) {
    let mut s = String::new();
    let mut msl = Vec::new();
    for k in 0..5 {
        let alt = 2.5 + 0.1 * f64::from(k);
        let sep = if with_separation { "-32.0" } else { "" };
        s.push_str(&sentence(&format!(
            "GPGGA,10000{k}.00,2706.00000,N,05612.{k:05},E,4,12,0.8,{alt:.1},M,{sep},M,,"
        )));
        s.push_str(&sentence(&format!(
            "GPRMC,10000{k}.00,A,2706.00000,N,05612.{k:05},E,10.000,90.00,010626,,,A"
        )));
        msl.push(format!("{alt:.1}").parse::<f64>().unwrap());
    }
    (s, msl)
}

/// The trial `name` of [`nmea_log`] (with or without the geoid separation), loaded;
/// with the log's mean-sea-level altitudes.
fn load_nmea(name: &str, with_separation: bool) -> (seakeep::ingest::Ingested, Vec<f64>) {
    let d = dir(name);
    let (log, msl) = nmea_log(with_separation);
    std::fs::write(d.join("gps.nmea"), log).unwrap();
    let source = "[[source]]\npath = \"gps.nmea\"\nformat = \"nmea\"\n";
    (load(&trial(&d, name, source)).unwrap(), msl)
}

#[test]
fn nmea_gga_altitude_plus_geoid_separation_is_the_ellipsoidal_height() {
    let (t, msl) = load_nmea("nmea", true);
    let alt = t.channel("alt").expect("alt channel");
    let want: Vec<f64> = msl.iter().map(|h| h + -32.0).collect();
    assert_eq!(alt, want.as_slice());
    assert!(t.meta("alt").unwrap().source.contains("ellipsoidal"));
    assert_eq!(t.channel("gps_fix").unwrap(), &[4.0; 5]);
    assert!(
        t.channel("vel_u").is_none(),
        "NMEA 0183 has no vertical velocity"
    );
}

#[test]
fn nmea_gga_without_separation_keeps_the_msl_altitude_and_says_so() {
    let (t, msl) = load_nmea("nmea-msl", false);
    assert_eq!(t.channel("alt").unwrap(), msl.as_slice());
    assert!(t.meta("alt").unwrap().source.contains("mean sea level"));
    assert!(
        !t.quality
            .findings
            .iter()
            .any(|f| f.kind == FindingKind::Datum)
    );
}

#[test]
fn nmea_heights_on_mixed_datums_stay_msl_with_a_datum_warning() {
    let d = dir("nmea-mixed");
    let (with, msl) = nmea_log(true);
    let (without, _) = nmea_log(false);
    // the first two fixes with the separation, the rest without
    let lines: Vec<&str> = with
        .lines()
        .take(4)
        .chain(without.lines().skip(4))
        .collect();
    std::fs::write(d.join("gps.nmea"), lines.join("\n")).unwrap();
    let t = load(&trial(
        &d,
        "nmea-mixed",
        "[[source]]\npath = \"gps.nmea\"\nformat = \"nmea\"\n",
    ))
    .unwrap();
    assert_eq!(t.channel("alt").unwrap(), msl.as_slice());
    let f = t
        .quality
        .findings
        .iter()
        .find(|f| f.kind == FindingKind::Datum)
        .expect("a datum finding");
    assert_eq!(f.channel.as_deref(), Some("alt"));
    assert!(f.message.contains("3 of 5"), "{}", f.message);
}

fn stamp(k: u32, rate_hz: u32) -> Time {
    Time {
        sec: T0_S + (k / rate_hz) as i32,
        nanosec: (k % rate_hz) * (1_000_000_000 / rate_hz),
    }
}

/// An MCAP with `/gps/fix` (NavSatFix), `/gps/vel` (TwistStamped) and `/gps/vel_cov`
/// (TwistWithCovarianceStamped), 10 messages each at 5 Hz; message 3 of `/gps/fix` has
/// no fix.
fn write_gnss_mcap(path: &Path) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .create(file)
        .unwrap();
    let mut channel = |schema: &str, msgdef: String, topic: &str| {
        let id = w.add_schema(schema, "ros2msg", msgdef.as_bytes()).unwrap();
        w.add_channel(id, topic, "cdr", &BTreeMap::new()).unwrap()
    };
    let fix_ch = channel(ros2::NAVSATFIX_SCHEMA, ros2::navsatfix_msgdef(), "/gps/fix");
    let tw_ch = channel(
        ros2::TWIST_STAMPED_SCHEMA,
        ros2::twist_stamped_msgdef(),
        "/gps/vel",
    );
    let twc_ch = channel(
        ros2::TWIST_COV_STAMPED_SCHEMA,
        ros2::twist_cov_stamped_msgdef(),
        "/gps/vel_cov",
    );
    for k in 0..10u32 {
        let header = Header {
            stamp: stamp(k, 5),
            frame_id: "gps".into(),
        };
        let log_time = (header.stamp.seconds() * 1e9) as u64 + 1_000_000;
        let fix = NavSatFix {
            header: header.clone(),
            status: NavSatStatus {
                status: if k == 3 { -1 } else { 2 },
                service: 1,
            },
            latitude: 26.95,
            longitude: 56.3,
            altitude: -29.4 + 0.01 * f64::from(k),
            position_covariance: [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 2.25e-4],
            position_covariance_type: 2,
        };
        let v = Vector3 {
            x: 7.5 + 0.5 * f64::from(k),
            y: -3.25,
            z: 0.125 * f64::from(k) - 0.5,
        };
        let twist = Twist {
            linear: v,
            angular: Vector3::default(),
        };
        let mut cov = [[0.0; 6]; 6];
        (cov[0][0], cov[1][1], cov[2][2]) = (0.0025, 0.0025, 0.0004);
        let twc = TwistWithCovarianceStamped {
            header: header.clone(),
            twist: TwistWithCovariance {
                twist,
                covariance: cov,
            },
        };
        let tw = TwistStamped { header, twist };
        for (ch, data) in [
            (fix_ch, ros2::encode_cdr(&fix).unwrap()),
            (tw_ch, ros2::encode_cdr(&tw).unwrap()),
            (twc_ch, ros2::encode_cdr(&twc).unwrap()),
        ] {
            let h = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: k,
                log_time,
                publish_time: log_time,
            };
            w.write_to_known_channel(&h, &data).unwrap();
        }
    }
    w.finish().unwrap();
}

#[test]
fn mcap_navsatfix_height_and_twist_velocity_read_back_exactly() {
    let d = dir("mcap");
    write_gnss_mcap(&d.join("gnss.mcap"));
    let src = |topic: &str| {
        format!("[[source]]\npath = \"gnss.mcap\"\nformat = \"mcap\"\ntopic = \"{topic}\"\n")
    };
    // each topic its own trial, so that its fixes are the time base (placed, not
    // interpolated) and read back bit for bit
    let t = load(&trial(&d, "mcap", &src("/gps/fix"))).unwrap();
    assert_eq!(t.frame.height(), 10);
    let alt = t.channel("alt").unwrap();
    for (k, a) in alt.iter().enumerate() {
        if k == 3 {
            assert!(a.is_nan(), "no fix: NaN height");
        } else {
            assert_eq!(*a, -29.4 + 0.01 * k as f64, "alt[{k}]");
        }
    }
    let alt_std = t.channel("alt_std").unwrap();
    assert_eq!(alt_std[0], 2.25e-4f64.sqrt());
    assert!(t.meta("alt").unwrap().source.contains("ellipsoidal"));
    assert_eq!(t.channel("gps_fix").unwrap()[0], 2.0);
    let t = load(&trial(&d, "mcap-vel", &src("/gps/vel"))).unwrap();
    let (ve, vn, vu) = (
        t.channel("vel_e").unwrap(),
        t.channel("vel_n").unwrap(),
        t.channel("vel_u").unwrap(),
    );
    for k in 0..10 {
        assert_eq!(ve[k], 7.5 + 0.5 * k as f64);
        assert_eq!(vn[k], -3.25);
        assert_eq!(vu[k], 0.125 * k as f64 - 0.5);
    }
    assert!(
        t.channel("vel_std").is_none(),
        "TwistStamped has no covariance"
    );
    assert!(t.meta("vel_u").unwrap().source.contains("twist.linear.z"));

    let c = load(&trial(&d, "mcap-cov", &src("/gps/vel_cov"))).unwrap();
    assert_eq!(c.channel("vel_u").unwrap(), vu);
    let want = ((0.0025 + 0.0025 + 0.0004) / 3.0f64).sqrt();
    assert!(c.channel("vel_std").unwrap().iter().all(|s| *s == want));

    // a field mapping works on the new CDR types too
    let j = load(&trial(
        &d,
        "mcap-field",
        &format!(
            "{}[source.channels]\nvel_u = {{ field = \"twist.linear.z\", unit = \"m/s\" }}\n",
            src("/gps/vel")
        ),
    ))
    .unwrap();
    assert_eq!(j.channel("vel_u").unwrap(), vu);
}

#[test]
fn csv_columns_map_height_velocity_and_accuracy_and_flag_implausible_heights() {
    let d = dir("csv");
    let mut text = String::from("t,h,ve,vn,vd,vacc_mm,fix\n");
    for k in 0..20 {
        let h = if k == 7 {
            20_000.0
        } else {
            1.25 + 0.01 * f64::from(k)
        };
        text.push_str(&format!(
            "{:.1},{h},{},-0.5,{},{},4\n",
            f64::from(k) * 0.1,
            0.25 * f64::from(k),
            0.125 - 0.0625 * f64::from(k % 3),
            15 + k % 2
        ));
    }
    std::fs::write(d.join("gps.csv"), text).unwrap();
    let t = load(&trial(
        &d,
        "csv",
        r#"[[source]]
path = "gps.csv"
format = "csv"
frame = "FRD"
time = { column = "t", unit = "s" }
[source.channels]
alt = { column = "h", unit = "m" }
vel_e = { column = "ve", unit = "m/s" }
vel_n = { column = "vn", unit = "m/s" }
vel_u = { column = "vd", unit = "m/s" }
alt_std = { column = "vacc_mm", unit = "mm" }
gps_fix = { column = "fix", unit = "1" }
"#,
    ))
    .unwrap();
    let alt = t.channel("alt").unwrap();
    assert_eq!(alt[3], 1.25 + 0.01 * 3.0);
    assert!(alt[7].is_nan(), "20 km is implausible");
    assert!(
        t.quality
            .findings
            .iter()
            .any(|f| f.kind == FindingKind::OutOfRange && f.channel.as_deref() == Some("alt"))
    );
    // FRD: the world is NED, vel_u = -vel_d; east and north as they are
    let vu = t.channel("vel_u").unwrap();
    assert_eq!(vu[1], -(0.125 - 0.0625));
    assert_eq!(t.channel("vel_e").unwrap()[4], 1.0);
    assert_eq!(t.channel("vel_n").unwrap()[4], -0.5);
    assert_eq!(t.channel("alt_std").unwrap()[0], 15.0 * 1e-3);
    assert_eq!(t.channel("alt_std").unwrap()[1], 16.0 * 1e-3);
    assert_eq!(t.channel("gps_fix").unwrap()[0], 4.0);
}
