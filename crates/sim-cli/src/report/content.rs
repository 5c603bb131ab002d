//! The report's text, tables and verdicts, computed from the runs.

use sim::headline::CaseStatus;
use sim::registry;
use sim::scenario::{ScenarioError, VariantName};
use sim::sweep::Study;

use super::doc::{Block, sig};
use super::runs::{Job, SETTLE_BANDS_M, Trace};
use crate::compare::Comparison;
use crate::sweep::outputs::Results;

/// The drift case's larger e-modification.
const BIG_DELTA: f64 = 10.0;
/// Weight norms of the drift case every this many seconds.
const DRIFT_EVERY_S: f64 = 50.0;

/// The traced runs, labelled `scenario/controller`.
pub(super) fn trace_jobs() -> Result<Vec<Job>, ScenarioError> {
    let mut jobs = Vec::new();
    let paper = registry::scenario("paper")?;
    for v in VariantName::ALL {
        jobs.push(Job {
            label: format!("paper/{v}"),
            scenario: paper.clone().with_controller(v),
            weight_every_s: 0.0,
        });
    }
    let long = registry::scenario("paper-long")?;
    for v in [VariantName::Nn, VariantName::NnPlain] {
        jobs.push(Job {
            label: format!("paper-long/{v}"),
            scenario: long.clone().with_controller(v),
            weight_every_s: 0.0,
        });
    }
    let drift = registry::scenario("drift-stress")?;
    for v in [VariantName::NnPlain, VariantName::Nn] {
        jobs.push(Job {
            label: format!("drift-stress/{v}"),
            scenario: drift.clone().with_controller(v),
            weight_every_s: DRIFT_EVERY_S,
        });
    }
    let big = format!("{BIG_DELTA}");
    jobs.push(Job {
        label: "drift-stress/nn-delta".into(),
        scenario: drift.with_sets(&[
            format!("controller.nn1.network.law.delta={big}"),
            format!("controller.nn2.network.law.delta={big}"),
        ])?,
        weight_every_s: DRIFT_EVERY_S,
    });
    Ok(jobs)
}

fn trace<'a>(traced: &'a [(String, Trace)], label: &str) -> &'a Trace {
    &traced
        .iter()
        .find(|(l, _)| l == label)
        .unwrap_or_else(|| unreachable!("the job list has `{label}`"))
        .1
}

fn norm(v: &[f64]) -> f64 {
    libm::sqrt(v.iter().map(|x| x * x).sum())
}

fn seconds(t: Option<f64>) -> String {
    t.map_or("never (to the end)".into(), |t| {
        format!("{} s", sig(Some(t)))
    })
}

/// "from t = X s on", or that it never stays.
fn from_t(t: Option<f64>) -> String {
    t.map_or("at no time to the end of the run".into(), |t| {
        format!("from t = {} s on", sig(Some(t)))
    })
}

fn ratio(a: f64, b: f64) -> String {
    format!("{}x", sig(Some(a / b)))
}

/// `a` against `b` in words: lower is better.
fn better(a: f64, b: f64) -> &'static str {
    if a < b { "lower" } else { "not lower" }
}

pub(super) fn document(
    comparison: &Comparison,
    traced: &[(String, Trace)],
    study: &Study,
    sweep: &Results,
) -> Vec<Block> {
    let mut b = Vec::new();
    b.push(Block::Heading(1, "Reproduction report".into()));
    b.push(Block::Para(
        "What this project measures of the controller of the paper *Neural Network-Based Adaptive Control of Robotic Manipulator: Application to a Three Links Cylindrical Robot*, next to what the paper says of it, and how the controller compares with the baselines. Every number and every verdict below is computed by `cargo xtask report` (the same as `sim report --out docs`), which runs what it needs and rewrites this file, its HTML version `reproduction.html` and the figures in `reproduction/`; CI regenerates it and checks it is the committed file. The scenarios are those of `sim list`; `docs/paper-scenario.md` fixes the paper's run, and the controllers are described in the README.".into(),
    ));
    claims(&mut b, comparison, traced);
    figures(&mut b);
    paper_table(&mut b, comparison);
    comparison_table(&mut b, comparison);
    monte_carlo(&mut b, study, sweep);
    summary(&mut b, comparison, traced, sweep);
    b
}

/// The closing section: what the numbers above say, each line computed.
fn summary(b: &mut Vec<Block>, c: &Comparison, traced: &[(String, Trace)], sweep: &Results) {
    b.push(Block::Heading(2, "What the numbers say".into()));
    let last = |s: &str, v: &str| metric(c, s, v, "rms_last");
    let mut scenarios: Vec<&str> = Vec::new();
    for r in &c.rows {
        if !scenarios.contains(&r.scenario.as_str()) {
            scenarios.push(&r.scenario);
        }
    }
    let count = |f: &dyn Fn(&str) -> Option<bool>| {
        let known: Vec<bool> = scenarios.iter().filter_map(|s| f(s)).collect();
        (known.iter().filter(|&&x| x).count(), known.len())
    };
    let lt = |a: Option<f64>, b: Option<f64>| Some(a? < b?);
    let mut lines = Vec::new();
    let (w, n) = count(&|s| {
        Some(lt(last(s, "nn"), last(s, "pd"))? && lt(last(s, "nn"), last(s, "pd-smc"))?)
    });
    lines.push(format!(
        "Against the model-free baselines the network helps: `nn` has a lower last-window error than both `pd` and `pd-smc` in {w} of the {n} scenarios where all three complete."
    ));
    let (w, n) = count(&|s| lt(last(s, "nn"), last(s, "pd-g")));
    lines.push(format!(
        "Against PD with exact gravity compensation (`pd-g`), `nn` has the lower last-window error in {w} of {n} scenarios: {}",
        if 2 * w < n {
            "what the network learns within a run is mostly the gravity that `pd-g` is given"
        } else {
            "the network learns more than gravity"
        }
    ));
    let best_ct = scenarios
        .iter()
        .filter(|s| {
            let ct = last(s, "ct");
            ct.is_some()
                && VariantName::ALL
                    .iter()
                    .all(|v| last(s, v.as_str()).is_none_or(|x| ct <= Some(x)))
        })
        .count();
    let (w, n) = count(&|s| lt(last(s, "ct-mass20"), last(s, "nn")));
    lines.push(format!(
        "Computed torque with the exact model (`ct`) has the lowest last-window error in {best_ct} of {} scenarios; with every mass 20 % high in its model (`ct-mass20`) it still beats `nn` in {w} of {n}.",
        scenarios.len()
    ));
    let unmodelled: Vec<String> = [
        "paper-payload",
        "paper-friction",
        "paper-disturbance",
        "paper-combined",
    ]
    .iter()
    .filter_map(|s| {
        Some(format!(
            "`{s}` {} against {} ({})",
            sig(Some(last(s, "nn")?)),
            sig(Some(last(s, "ct")?)),
            if last(s, "nn")? < last(s, "ct")? {
                "`nn` lower"
            } else {
                "`ct` lower"
            }
        ))
    })
    .collect();
    lines.push(format!(
        "Where the plant has what no model has (a payload, friction, disturbances), the network's compensation competes with the exact model's: last-window error of `nn` against `ct`: {}.",
        unmodelled.join("; ")
    ));
    let nn = trace(traced, "paper/nn");
    lines.push(format!(
        "The network learns slowly at the paper's rates: on the stroke joint it carries half of gravity after {} and 90 % {}; the paper's 60 s show the learning, not its end (in `paper-long`, 241 s, the last-window error falls to {} m).",
        seconds(nn.gravity_half_t),
        match nn.gravity_90_t {
            Some(t) => format!("after {}", seconds(Some(t))),
            None => "not within the 60 s".into(),
        },
        sig(last("paper-long", "nn")),
    ));
    let rel = scenarios
        .iter()
        .filter_map(|s| {
            let (a, b) = (last(s, "nn")?, last(s, "nn-plain")?);
            Some(libm::fabs(a - b) / b)
        })
        .fold(0.0f64, f64::max);
    let drift_rel = {
        let end = |l: &str| {
            trace(traced, &format!("drift-stress/{l}"))
                .weights
                .last()
                .map(|(_, w)| norm(w))
        };
        match (end("nn"), end("nn-plain")) {
            (Some(e), Some(p)) => Some(100.0 * libm::fabs(e - p) / p),
            _ => None,
        }
    };
    lines.push(format!(
        "e-modification with delta = 0.01 changes little in these runs: the last-window errors of `nn` and `nn-plain` differ by at most {} % over every scenario, and the final weight norms of the drift case by {} %.",
        sig(Some(100.0 * rel)),
        sig(drift_rel)
    ));
    let chat = |v: &str| metric(c, "paper", v, "chat");
    lines.push(format!(
        "The chattering of `nn` is that of its sliding term: {} per sample against {} for `pd-smc` and {} for `pd`.",
        sig(chat("nn")),
        sig(chat("pd-smc")),
        sig(chat("pd"))
    ));
    let failures: u64 = sweep.summaries.iter().map(|s| s.counts.failures()).sum();
    lines.push(format!(
        "Over the Monte Carlo study's {} runs, {failures} failed; the paired comparison above says how often `nn` wins case by case.",
        sweep.rows.len()
    ));
    b.push(Block::List(lines));
}

fn metric(c: &Comparison, scenario: &str, controller: &str, name: &str) -> Option<f64> {
    c.row(scenario, controller)
        .filter(|r| r.headline.status == CaseStatus::Completed)
        .and_then(|r| r.headline.get(name))
}

fn claims(b: &mut Vec<Block>, c: &Comparison, traced: &[(String, Trace)]) {
    b.push(Block::Heading(
        2,
        "The paper's claims and what is measured".into(),
    ));
    let nn = trace(traced, "paper/nn");
    let m = &nn.metrics;
    let mut rows = Vec::new();

    // 1. Tracking.
    rows.push(vec![
        "The path is followed after a finite time, with a small bounded error (the paper's error figure).".into(),
        format!(
            "Paper run, `nn`: the tool's path error stays within {} mm {} and within {} mm {}; over the last 10 s its RMS per axis is {} m (x, y, z), its largest value {} m.",
            SETTLE_BANDS_M[1] * 1e3,
            from_t(nn.settle_t[1]),
            SETTLE_BANDS_M[0] * 1e3,
            from_t(nn.settle_t[0]),
            m.task_rms_window.iter().map(|v| sig(Some(*v))).collect::<Vec<_>>().join(", "),
            sig(m.task_max_abs_window.iter().copied().reduce(f64::max)),
        ),
        match nn.settle_t {
            [Some(_), _] => "holds: the error settles within a finite time".into(),
            [None, Some(_)] => format!("holds for a {} mm band; the error has not settled within {} mm by the end of the run", SETTLE_BANDS_M[1] * 1e3, SETTLE_BANDS_M[0] * 1e3),
            [None, None] => "does not hold within 60 s".into(),
        },
    ]);

    // 2. Torques and chattering.
    let chat = |v: &str| metric(c, "paper", v, "chat").unwrap_or(f64::NAN);
    let (chat_nn, chat_pd, chat_smc) = (chat("nn"), chat("pd"), chat("pd-smc"));
    rows.push(vec![
        "The torques stay in an acceptable range and show very little chattering (the paper's torque figure).".into(),
        format!(
            "Paper run, `nn`: largest torques {} (N, N m, N); chattering (mean `|u_k - u_(k-1)|`, summed over joints) {} per sample, {} that of `pd` and {} that of `pd-smc`.",
            m.max_abs_u.iter().map(|v| sig(Some(*v))).collect::<Vec<_>>().join(", "),
            sig(Some(chat_nn)),
            ratio(chat_nn, chat_pd),
            ratio(chat_nn, chat_smc),
        ),
        if chat_nn <= chat_smc {
            "torques bounded; the chattering is that of the sliding term (no more than PD + sliding mode), far above plain PD".into()
        } else {
            "torques bounded; more chattering than PD + sliding mode".into()
        },
    ]);

    // 3. The network learns the nonlinearities: gravity on the stroke.
    let long = trace(traced, "paper-long/nn");
    let z_nn = metric(c, "paper", "nn", "rms_last_z");
    let z_pd = metric(c, "paper", "pd", "rms_last_z");
    let z_pdg = metric(c, "paper", "pd-g", "rms_last_z");
    rows.push(vec![
        "The network learns and compensates the nonlinearities of the dynamics.".into(),
        format!(
            "The stroke joint's only nonlinearity is gravity, `m_R g` = 9.8 N. The network's output carries half of it {} and 90 % of it {} (paper run, `nn`); at 60 s it carries {} %, at 241 s {} %. Last-10-s RMS of the z error: `nn` {} m, `pd` (no compensation) {} m, `pd-g` (exact gravity) {} m.",
            from_t(nn.gravity_half_t),
            from_t(nn.gravity_90_t),
            sig(nn.gravity_share_end.map(|s| 100.0 * s)),
            sig(long.gravity_share_end.map(|s| 100.0 * s)),
            sig(z_nn),
            sig(z_pd),
            sig(z_pdg),
        ),
        match (nn.gravity_90_t, z_nn, z_pd) {
            (Some(_), Some(a), Some(p)) if a < p => "holds, slowly: the network learns gravity within the run and beats PD on z, but not exact gravity compensation".into(),
            (None, Some(a), Some(p)) if a < p => "partly: the network does not carry 90 % of gravity within 60 s, though it beats PD on z".into(),
            _ => "does not hold on z".into(),
        },
    ]);

    // 4. Against the baselines, 60 s and 241 s.
    let cmp = |s: &str, v: &str| metric(c, s, v, "rms_last").unwrap_or(f64::NAN);
    let mut verdicts = Vec::new();
    for (s, len) in [("paper", "60 s"), ("paper-long", "241 s")] {
        let (n, p, smc) = (cmp(s, "nn"), cmp(s, "pd"), cmp(s, "pd-smc"));
        verdicts.push(format!(
            "{len}: `nn` {} m, `pd` {} m, `pd-smc` {} m ({} than PD, {} than PD + sliding mode)",
            sig(Some(n)),
            sig(Some(p)),
            sig(Some(smc)),
            better(n, p),
            better(n, smc)
        ));
    }
    let beats = ["paper", "paper-long"]
        .iter()
        .all(|s| cmp(s, "nn") < cmp(s, "pd") && cmp(s, "nn") < cmp(s, "pd-smc"));
    rows.push(vec![
        "The network enhances the PD and sliding-mode controller.".into(),
        format!(
            "Joint-error RMS (norm over joints) over the last 10 s: {}.",
            verdicts.join("; ")
        ),
        if beats {
            "holds in both runs".into()
        } else {
            "does not hold in every run".into()
        },
    ]);

    // 5. e-modification.
    let drift: Vec<(&str, &Trace)> = ["nn-plain", "nn", "nn-delta"]
        .iter()
        .map(|l| (*l, trace(traced, &format!("drift-stress/{l}"))))
        .collect();
    let end_norm = |t: &Trace| t.weights.last().map(|(_, w)| norm(w));
    let (plain, emod, big) = (
        end_norm(drift[0].1),
        end_norm(drift[1].1),
        end_norm(drift[2].1),
    );
    let z = |t: &Trace| t.metrics.joint_rms_window.get(2).copied();
    let rel = match (plain, emod) {
        (Some(p), Some(e)) => Some(libm::fabs(p - e) / p),
        _ => None,
    };
    rows.push(vec![
        "e-modification keeps the weights bounded when disturbances and noise break the excitation condition.".into(),
        format!(
            "`drift-stress` (a set point under noise and a disturbance, 300 s): the weight norm at the end (both networks) is {} under the plain law, {} with the paper's delta = 0.01 (a relative difference of {}), and {} with delta = {BIG_DELTA}, whose last-10-s z error is {} m against {} m.",
            sig(plain),
            sig(emod),
            sig(rel),
            sig(big),
            sig(z(drift[2].1)),
            sig(z(drift[1].1)),
        ),
        match rel {
            Some(r) if r < 0.01 => "with delta = 0.01 e-modification changes the weights by under 1 %: it bounds them in the proof, but at this delta the bound is far away; a larger delta holds them, at a cost in tracking".into(),
            _ => "e-modification changes the weights measurably".into(),
        },
    ]);
    b.push(Block::Table(
        vec![
            "The paper's claim (in this project's words)".into(),
            "Measured here".into(),
            "Verdict".into(),
        ],
        rows,
    ));

    // The weight norms of the drift case over time.
    let mut head = vec!["t (s)".to_string()];
    head.extend(["plain law", "e-mod, delta = 0.01", "e-mod, delta = 10"].map(String::from));
    let n = drift
        .iter()
        .map(|(_, t)| t.weights.len())
        .min()
        .unwrap_or(0);
    let table = (0..n)
        .map(|i| {
            let mut r = vec![sig(Some(drift[0].1.weights[i].0))];
            r.extend(drift.iter().map(|(_, t)| sig(Some(norm(&t.weights[i].1)))));
            r
        })
        .collect();
    b.push(Block::Para(
        "Weight norm `|Theta_hat|_F` of both networks together on `drift-stress`:".into(),
    ));
    b.push(Block::Table(head, table));
}

fn figures(b: &mut Vec<Block>) {
    b.push(Block::Heading(2, "Figures of the paper run".into()));
    b.push(Block::Figure(
        "reproduction/paper-nn-fig4_errors.svg".into(),
        "Tracking errors of the paper run under `nn` (the paper's error figure)".into(),
    ));
    b.push(Block::Figure(
        "reproduction/paper-nn-fig7_torques.svg".into(),
        "Torques of the paper run under `nn` (the paper's torque figure)".into(),
    ));
    b.push(Block::Figure(
        "reproduction/paper-nn-adaptation.svg".into(),
        "Sliding gains and weight norms of the paper run under `nn`".into(),
    ));
}

fn paper_table(b: &mut Vec<Block>, c: &Comparison) {
    b.push(Block::Heading(
        2,
        "The paper scenario under every controller".into(),
    ));
    b.push(Block::Para(
        "Joint errors as the norm over the three joints of the per-joint RMS, over the whole run and over its last 10 s; the largest torque over joints; chattering summed over joints. `paper` is 60 s, `paper-long` 241 s (one period of the stroke).".into(),
    ));
    let mut rows = Vec::new();
    for v in VariantName::ALL {
        let name = v.as_str();
        let g = |s: &str, m: &str| sig(metric(c, s, name, m));
        rows.push(vec![
            format!("`{name}`"),
            v.description().into(),
            g("paper", "rms"),
            g("paper", "rms_last"),
            g("paper-long", "rms"),
            g("paper-long", "rms_last"),
            g("paper", "max_u"),
            g("paper", "chat"),
        ]);
    }
    b.push(Block::Table(
        [
            "controller",
            "what it is",
            "RMS, 60 s",
            "RMS, last 10 of 60 s",
            "RMS, 241 s",
            "RMS, last 10 of 241 s",
            "max torque, 60 s",
            "chattering, 60 s",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    ));
}

fn comparison_table(b: &mut Vec<Block>, c: &Comparison) {
    b.push(Block::Heading(
        2,
        "The scenarios under every controller".into(),
    ));
    b.push(Block::Para(
        "Last-10-s (last-window) joint-error RMS, norm over joints, as `sim compare` computes it (with no argument `sim compare` runs every built-in scenario; this table has the paper's scenario, its perturbations, the unstable sampling and the other robots). A run the validator refuses (the sampled-data bound) shows `invalid`, a run that diverges `diverged`. The lowest value of each row is in bold.".into(),
    ));
    let mut scenarios: Vec<&str> = Vec::new();
    for r in &c.rows {
        if !scenarios.contains(&r.scenario.as_str()) {
            scenarios.push(&r.scenario);
        }
    }
    let mut controllers: Vec<String> = VariantName::ALL
        .iter()
        .map(|v| v.as_str().to_string())
        .collect();
    if c.rows
        .iter()
        .any(|r| r.controller == crate::compare::AS_WRITTEN)
    {
        controllers.push(crate::compare::AS_WRITTEN.into());
    }
    let mut rows = Vec::new();
    let mut wins = vec![0usize; controllers.len()];
    for s in &scenarios {
        let cells: Vec<Option<(CaseStatus, Option<f64>)>> = controllers
            .iter()
            .map(|k| {
                c.row(s, k)
                    .map(|r| (r.headline.status, r.headline.get("rms_last")))
            })
            .collect();
        let best = cells
            .iter()
            .enumerate()
            .filter_map(|(i, x)| match x {
                Some((CaseStatus::Completed, Some(v))) => Some((i, *v)),
                _ => None,
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i);
        if let Some(i) = best {
            wins[i] += 1;
        }
        let mut row = vec![format!("`{s}`")];
        for (i, x) in cells.iter().enumerate() {
            row.push(match x {
                None => "".into(),
                Some((CaseStatus::Completed, v)) if Some(i) == best => format!("**{}**", sig(*v)),
                Some((CaseStatus::Completed, v)) => sig(*v),
                Some((st, _)) => st.as_str().into(),
            });
        }
        rows.push(row);
    }
    let mut head = vec!["scenario".to_string()];
    head.extend(controllers.iter().map(|k| format!("`{k}`")));
    b.push(Block::Table(head, rows));
    b.push(Block::Figure(
        "reproduction/compare.svg".into(),
        "Last-window error and chattering of every pair (`sim compare`)".into(),
    ));
    let list = controllers
        .iter()
        .zip(&wins)
        .filter(|(_, w)| **w > 0)
        .map(|(k, w)| format!("`{k}` {w}"))
        .collect::<Vec<_>>()
        .join(", ");
    b.push(Block::Para(format!(
        "Lowest last-window error, by number of scenarios: {list}."
    )));
}

fn monte_carlo(b: &mut Vec<Block>, study: &Study, r: &Results) {
    b.push(Block::Heading(2, "A Monte Carlo study".into()));
    let varied = r
        .manifest
        .vary
        .iter()
        .map(|v| format!("`{}` {}", v.path, v.dist))
        .collect::<Vec<_>>()
        .join("; ");
    b.push(Block::Para(format!(
        "`sim sweep {} --cases {}`: {} (seed {}, base `{}`). Drawn per case: {}. Each case runs under every controller with the same drawn values.",
        study.file(),
        study.cases(),
        study.description(),
        study.seed(),
        study.base(),
        varied
    )));
    let metrics = ["rms_last", "max_u", "chat"];
    let mut head = vec![
        "controller".to_string(),
        "completed / diverged / invalid".into(),
    ];
    for m in metrics {
        for s in ["mean", "p50", "p95", "worst"] {
            head.push(format!("`{m}` {s}"));
        }
    }
    let mut rows = Vec::new();
    for s in &r.summaries {
        let mut row = vec![
            format!("`{}`", s.controller),
            format!(
                "{} / {} / {}",
                s.counts.completed, s.counts.diverged, s.counts.invalid
            ),
        ];
        for m in metrics {
            let st = s.metrics.iter().find(|(n, _)| n == m).map(|(_, st)| st);
            for f in [
                st.and_then(|x| x.mean),
                st.and_then(|x| x.p50),
                st.and_then(|x| x.p95),
                st.and_then(|x| x.worst),
            ] {
                row.push(sig(f));
            }
        }
        rows.push(row);
    }
    b.push(Block::Table(head, rows));
    b.push(Block::Figure(
        "reproduction/sweep-ecdf.svg".into(),
        "Distribution over the cases of the key metrics, one curve per controller".into(),
    ));
    // Paired: how often nn beats each other controller on the same case.
    let nn = r.manifest.controllers.iter().position(|c| c == "nn");
    if let Some(nn) = nn {
        let mut lines = Vec::new();
        for (j, other) in r
            .manifest
            .controllers
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != nn)
        {
            let mut wins = 0;
            let mut total = 0;
            for row in r.rows.iter().filter(|x| x.controller == nn) {
                let twin = r
                    .rows
                    .iter()
                    .find(|x| x.case == row.case && x.controller == j);
                if let (Some(a), Some(Some(o))) =
                    (row.metric("rms_last"), twin.map(|t| t.metric("rms_last")))
                {
                    total += 1;
                    if a < o {
                        wins += 1;
                    }
                }
            }
            lines.push(format!(
                "`nn` has the lower last-window error than `{other}` in {wins} of {total} cases"
            ));
        }
        b.push(Block::List(lines));
    }
}
