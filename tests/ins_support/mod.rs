//! Shared loading of the smsfusion golden files (`tests/golden/ins_*.json`, made by
//! `tests/golden/gen_ins.py`) and comparison helpers for the integration tests.
#![allow(dead_code)]

use nalgebra::SMatrix;
use seakeep::motion::ins::{
    AidedIns, Aiding, ImuSample, InsParams, NavFrame, NominalState, ScalarAiding, SensorNoise,
    Smoother, Trajectory, Vec3, VecAiding,
};
use serde::Deserialize;

#[derive(Deserialize)]
pub struct Golden {
    pub reference_noise: RefNoise,
    pub params: Params,
    pub inputs: Inputs,
    pub truth: Truth,
    pub forward: Out,
    pub smoothed: Out,
}

/// How much smsfusion's own smoothed output moves when its explicit inverse
/// of P_prior is replaced by a scaled solve (rounding sensitivity, see
/// `gen_ins.py::reference_noise`).
#[derive(Deserialize, Debug, Clone, Copy)]
pub struct RefNoise {
    pub smoothed_state_rel: f64,
    #[serde(rename = "smoothed_P_diag_rel")]
    pub smoothed_p_diag_rel: f64,
}

#[derive(Deserialize)]
pub struct Noise {
    #[serde(rename = "N")]
    pub n: f64,
    #[serde(rename = "B")]
    pub b: f64,
    pub tau_cb: f64,
}

#[derive(Deserialize)]
pub struct Params {
    pub fs: f64,
    pub g: f64,
    pub nav_frame: String,
    pub lever_arm: [f64; 3],
    pub err_acc: Noise,
    pub err_gyro: Noise,
    pub ignore_bias_acc: bool,
    pub cold_start: bool,
    pub cov_smoothing: bool,
    pub x0: Vec<f64>,
    #[serde(rename = "P0")]
    pub p0: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
pub struct AidIn {
    #[serde(default)]
    pub index: Vec<usize>,
    #[serde(default)]
    pub pos: Vec<[f64; 3]>,
    pub pos_var: Option<[f64; 3]>,
    #[serde(default)]
    pub vel: Vec<[f64; 3]>,
    pub vel_var: Option<[f64; 3]>,
    #[serde(default)]
    pub head: Vec<f64>,
    pub head_var: Option<f64>,
    #[serde(default)]
    pub g_ref_index: Vec<usize>,
    pub g_var: Option<[f64; 3]>,
    pub vru_pos_var: Option<[f64; 3]>,
    pub vru_vel_var: Option<[f64; 3]>,
}

#[derive(Deserialize)]
pub struct Inputs {
    pub f_imu: Vec<[f64; 3]>,
    pub w_imu: Vec<[f64; 3]>,
    pub aiding: AidIn,
}

#[derive(Deserialize)]
pub struct Truth {
    pub index: Vec<usize>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f64; 3]>,
    pub euler: Vec<[f64; 3]>,
    pub bias_acc: [f64; 3],
    pub bias_gyro: [f64; 3],
}

#[derive(Deserialize)]
pub struct Out {
    pub index: Vec<usize>,
    pub x: Vec<[f64; 16]>,
    pub euler: Vec<[f64; 3]>,
    #[serde(rename = "P_diag")]
    pub p_diag: Vec<Vec<f64>>,
}

pub fn load(name: &str) -> Golden {
    load_path(&format!(
        "{}/tests/golden/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    ))
}

/// A golden file by path (the benchmark's longer input, `benches/ins_vs_smsfusion.py`).
pub fn load_path(path: &str) -> Golden {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).expect("golden JSON")
}

pub fn v3(a: &[f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

impl Golden {
    pub fn params(&self) -> InsParams {
        let p = &self.params;
        let mut ip = InsParams::new(p.fs);
        ip.gravity = p.g;
        ip.nav_frame = match p.nav_frame.as_str() {
            "NED" => NavFrame::Ned,
            "ENU" => NavFrame::Enu,
            other => panic!("nav frame {other}"),
        };
        ip.lever_arm = v3(&p.lever_arm);
        ip.acc = SensorNoise {
            white_noise_density: p.err_acc.n,
            bias_stability: p.err_acc.b,
            bias_corr_time: p.err_acc.tau_cb,
            bias_random_walk: 0.0,
        };
        ip.gyro = SensorNoise {
            white_noise_density: p.err_gyro.n,
            bias_stability: p.err_gyro.b,
            bias_corr_time: p.err_gyro.tau_cb,
            bias_random_walk: 0.0,
        };
        ip.cold_start = p.cold_start;
        // P0 given in the filter's own order: 15 or 12 (no acc-bias rows).
        let n = p.p0.len();
        let map = |i: usize| if n == 15 || i < 9 { i } else { i + 3 };
        let mut p0 = SMatrix::<f64, 15, 15>::zeros();
        for r in 0..n {
            for c in 0..n {
                p0[(map(r), map(c))] = p.p0[r][c];
            }
        }
        ip.p0 = p0;
        ip
    }

    pub fn x0(&self) -> NominalState {
        let mut a = [0.0; 16];
        a.copy_from_slice(&self.params.x0);
        NominalState::from_array(&a)
    }

    pub fn imu(&self) -> Vec<ImuSample> {
        self.inputs
            .f_imu
            .iter()
            .zip(&self.inputs.w_imu)
            .map(|(f, w)| ImuSample { f: v3(f), w: v3(w) })
            .collect()
    }

    /// Per-sample aiding exactly as `gen_ins.py` fed smsfusion.
    pub fn aiding(&self) -> Vec<Aiding> {
        let a = &self.inputs.aiding;
        let n = self.inputs.f_imu.len();
        let mut out = vec![Aiding::default(); n];
        if let (Some(pv), Some(vv)) = (a.vru_pos_var, a.vru_vel_var) {
            out.iter_mut()
                .for_each(|x| *x = Aiding::vru_with(v3(&pv), v3(&vv)));
        }
        for (j, &k) in a.index.iter().enumerate() {
            out[k].pos = Some(VecAiding {
                value: v3(&a.pos[j]),
                var: v3(&a.pos_var.unwrap()),
            });
            out[k].vel = Some(VecAiding {
                value: v3(&a.vel[j]),
                var: v3(&a.vel_var.unwrap()),
            });
            out[k].heading = Some(ScalarAiding {
                value: a.head[j],
                var: a.head_var.unwrap(),
            });
        }
        for &k in &a.g_ref_index {
            out[k].gravity_ref_var = Some(v3(&a.g_var.unwrap()));
        }
        out
    }

    /// Run forward filter + smoother over the golden input.
    pub fn run<const N: usize>(&self) -> (Trajectory<N>, Trajectory<N>, Smoother<N>) {
        let ins = AidedIns::<N>::new(&self.params(), self.x0()).unwrap();
        let imu = self.imu();
        let aid = self.aiding();
        let mut sm = Smoother::new(ins, imu.len(), self.params.cov_smoothing);
        for (s, a) in imu.iter().zip(&aid) {
            sm.update(s, a);
        }
        (sm.forward(), sm.smooth(), sm)
    }
}

/// Largest deviations between a Rust trajectory and a golden output.
#[derive(Debug, Default, Clone, Copy)]
pub struct Dev {
    /// max |Δ| / max_t |ref| per state component, maximised over components
    /// (position, velocity, biases), i.e. relative to each signal's range.
    pub rel_state: f64,
    /// max |Δq| (quaternion components, unit norm).
    pub abs_quat: f64,
    /// max |Δ euler| [rad].
    pub abs_euler: f64,
    /// max |ΔP_ii| / P_ii.
    pub rel_pdiag: f64,
}

pub fn compare<const N: usize>(t: &Trajectory<N>, r: &Out) -> Dev {
    let mut d = Dev::default();
    let comps: Vec<usize> = (0..6).chain(10..16).collect();
    for &c in &comps {
        let scale = r.x.iter().map(|x| x[c].abs()).fold(0.0, f64::max);
        if scale == 0.0 {
            // e.g. fixed zero acc bias: must stay exactly zero
            for (j, &k) in r.index.iter().enumerate() {
                assert_eq!(t.states[k].to_array()[c], r.x[j][c]);
            }
            continue;
        }
        for (j, &k) in r.index.iter().enumerate() {
            let e = (t.states[k].to_array()[c] - r.x[j][c]).abs() / scale;
            d.rel_state = d.rel_state.max(e);
        }
    }
    for (j, &k) in r.index.iter().enumerate() {
        let a = t.states[k].to_array();
        for (av, rv) in a[6..10].iter().zip(&r.x[j][6..10]) {
            d.abs_quat = d.abs_quat.max((av - rv).abs());
        }
        let e = t.states[k].euler();
        for c in 0..3 {
            d.abs_euler = d.abs_euler.max((e[c] - r.euler[j][c]).abs());
        }
        for (c, &pr) in r.p_diag[j].iter().enumerate() {
            d.rel_pdiag = d.rel_pdiag.max((t.p_diag[k][c] - pr).abs() / pr.abs());
        }
    }
    d
}
