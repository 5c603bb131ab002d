//! A sub-controller's network: basis and learning law.

use super::*;

fn n_per_input_count(field: &str, n: usize) -> Result<usize, ScenarioError> {
    count(field, n as u64, 1, MAX_BASIS as u64).map(|n| n as usize)
}

pub(super) fn make_basis(
    b: &BasisSpec,
    n_inputs: usize,
    path: &str,
) -> Result<AnyBasis, ScenarioError> {
    match b {
        BasisSpec::Separable(sb) => separable(sb, n_inputs, path).map(AnyBasis::Separable),
        BasisSpec::Joint(jb) => joint(jb, n_inputs, path).map(AnyBasis::Joint),
    }
}

/// A separable basis: explicit means or a uniform grid.
fn separable(
    sb: &SeparableSpec,
    n_inputs: usize,
    path: &str,
) -> Result<SeparableGaussian, ScenarioError> {
    if let Some(means) = &sb.means {
        no_grid(path, [sb.lo, sb.hi], sb.n_per_input, "means")?;
        if means.len() != 1 && means.len() != n_inputs {
            return Err(ScenarioError::WrongLength {
                field: format!("{path}.means"),
                expected: n_inputs,
                found: means.len(),
            });
        }
        let mut total = 0usize;
        for (i, row) in means.iter().enumerate() {
            if row.is_empty() {
                return Err(inconsistent(
                    &format!("{path}.means[{i}]"),
                    "needs at least one mean",
                ));
            }
            each(&format!("{path}.means[{i}]"), row, finite)?;
            total = total.saturating_add(row.len());
        }
        let rows = if means.len() == 1 { n_inputs } else { 1 };
        if total.saturating_mul(rows) > MAX_BASIS {
            return Err(ScenarioError::InvalidCount {
                field: format!("{path}.means"),
                value: total.saturating_mul(rows) as u64,
                reason: format!("at most {MAX_BASIS} basis functions"),
            });
        }
        let widths: Vec<Vec<f64>> = match (&sb.widths, sb.s) {
            (Some(_), Some(_)) => {
                return Err(inconsistent(
                    &format!("{path}.s"),
                    "give either s or widths, not both",
                ));
            }
            (Some(w), None) => {
                check_len(&format!("{path}.widths"), means.len(), w.len())?;
                for (i, (wr, mr)) in w.iter().zip(means).enumerate() {
                    check_len(&format!("{path}.widths[{i}]"), mr.len(), wr.len())?;
                    each(&format!("{path}.widths[{i}]"), wr, positive)?;
                }
                w.clone()
            }
            (None, s) => {
                let s = positive(&format!("{path}.s"), s.unwrap_or(3.0))?;
                means.iter().map(|r| vec![s; r.len()]).collect()
            }
        };
        let (means, widths) = if means.len() == 1 {
            (
                vec![means[0].clone(); n_inputs],
                vec![widths[0].clone(); n_inputs],
            )
        } else {
            (means.clone(), widths)
        };
        SeparableGaussian::new(means, widths).map_err(|e| rejected(path, e))
    } else {
        if sb.widths.is_some() {
            return Err(inconsistent(
                &format!("{path}.widths"),
                "explicit widths need explicit means",
            ));
        }
        let lo = finite(&format!("{path}.lo"), sb.lo.unwrap_or(-5.0))?;
        let hi = finite(&format!("{path}.hi"), sb.hi.unwrap_or(5.0))?;
        let n = n_per_input_count(&format!("{path}.n_per_input"), sb.n_per_input.unwrap_or(11))?;
        let s = positive(&format!("{path}.s"), sb.s.unwrap_or(3.0))?;
        if n > 1 && hi <= lo {
            return Err(invalid(
                &format!("{path}.hi"),
                hi,
                &format!("must exceed lo = {lo}"),
            ));
        }
        if n.saturating_mul(n_inputs) > MAX_BASIS {
            return Err(ScenarioError::InvalidCount {
                field: format!("{path}.n_per_input"),
                value: n as u64,
                reason: format!("{n_inputs} inputs x {n} exceeds {MAX_BASIS} basis functions"),
            });
        }
        SeparableGaussian::uniform_grid(n_inputs, lo, hi, n, s).map_err(|e| rejected(path, e))
    }
}

/// A joint basis: explicit centres or a tensor grid.
fn joint(jb: &JointSpec, n_inputs: usize, path: &str) -> Result<JointGaussian, ScenarioError> {
    if let Some(centers) = &jb.centers {
        no_grid(path, [jb.lo, jb.hi], jb.n_per_input, "centers")?;
        if centers.is_empty() || centers.len() > MAX_BASIS {
            return Err(ScenarioError::InvalidCount {
                field: format!("{path}.centers"),
                value: centers.len() as u64,
                reason: format!("must have 1..={MAX_BASIS} nodes"),
            });
        }
        for (i, c) in centers.iter().enumerate() {
            check_len(&format!("{path}.centers[{i}]"), n_inputs, c.len())?;
            each(&format!("{path}.centers[{i}]"), c, finite)?;
        }
        let widths = match (&jb.widths, jb.s) {
            (Some(_), Some(_)) => {
                return Err(inconsistent(
                    &format!("{path}.s"),
                    "give either s or widths, not both",
                ));
            }
            (Some(w), None) => {
                check_len(&format!("{path}.widths"), centers.len(), w.len())?;
                each(&format!("{path}.widths"), w, positive)?;
                w.clone()
            }
            (None, s) => {
                vec![positive(&format!("{path}.s"), s.unwrap_or(3.0))?; centers.len()]
            }
        };
        JointGaussian::new(centers.clone(), widths).map_err(|e| rejected(path, e))
    } else {
        if jb.widths.is_some() {
            return Err(inconsistent(
                &format!("{path}.widths"),
                "explicit widths need explicit centers",
            ));
        }
        let lo = finite(&format!("{path}.lo"), jb.lo.unwrap_or(-5.0))?;
        let hi = finite(&format!("{path}.hi"), jb.hi.unwrap_or(5.0))?;
        let n = n_per_input_count(&format!("{path}.n_per_input"), jb.n_per_input.unwrap_or(3))?;
        let s = positive(&format!("{path}.s"), jb.s.unwrap_or(3.0))?;
        if n > 1 && hi <= lo {
            return Err(invalid(
                &format!("{path}.hi"),
                hi,
                &format!("must exceed lo = {lo}"),
            ));
        }
        let nodes = u32::try_from(n_inputs)
            .ok()
            .and_then(|e| n.checked_pow(e))
            .filter(|&m| m <= MAX_BASIS);
        if nodes.is_none() {
            return Err(ScenarioError::InvalidCount {
                field: format!("{path}.n_per_input"),
                value: n as u64,
                reason: format!("{n}^{n_inputs} grid nodes exceed {MAX_BASIS}"),
            });
        }
        JointGaussian::grid(n_inputs, lo, hi, n, s).map_err(|e| rejected(path, e))
    }
}

/// Refuse grid parameters next to explicit `means` / `centers`.
fn no_grid(
    path: &str,
    [lo, hi]: [Option<f64>; 2],
    n_per_input: Option<usize>,
    explicit: &str,
) -> Result<(), ScenarioError> {
    for (k, given) in [
        ("lo", lo.is_some()),
        ("hi", hi.is_some()),
        ("n_per_input", n_per_input.is_some()),
    ] {
        if given {
            return Err(inconsistent(
                &format!("{path}.{k}"),
                format!("a grid parameter cannot be combined with explicit {explicit}"),
            ));
        }
    }
    Ok(())
}

fn make_rate(eta: &EtaSpec, n_basis: usize, path: &str) -> Result<LearningRate, ScenarioError> {
    match eta {
        EtaSpec::Scalar(v) => Ok(LearningRate::Scalar(positive(path, *v)?)),
        EtaSpec::Diagonal(v) => {
            check_len(path, n_basis, v.len())?;
            each(path, v, positive)?;
            Ok(LearningRate::Diagonal(v.clone()))
        }
    }
}

pub(super) fn make_law(l: &LawSpec, n_basis: usize, path: &str) -> Result<AnyLaw, ScenarioError> {
    let rate = make_rate(&l.eta, n_basis, &format!("{path}.eta"))?;
    let only = |field: &str, given: Option<f64>, kind: &str| match given {
        Some(v) => Err(inconsistent(
            &format!("{path}.{field}"),
            format!("{field} = {v} is given, but only kind = \"{kind}\" has a `{field}`"),
        )),
        None => Ok(()),
    };
    let leakage = match l.kind {
        LawKind::Gradient => {
            only("delta", l.delta, "e-mod")?;
            only("sigma", l.sigma, "sigma-mod")?;
            Leakage::None
        }
        LawKind::EMod => {
            only("sigma", l.sigma, "sigma-mod")?;
            let delta = l.delta.unwrap_or(LawSpec::DEFAULT_LEAKAGE);
            Leakage::EMod {
                delta: non_negative(&format!("{path}.delta"), delta)?,
            }
        }
        LawKind::SigmaMod => {
            only("delta", l.delta, "e-mod")?;
            let sigma = l.sigma.unwrap_or(LawSpec::DEFAULT_LEAKAGE);
            Leakage::Sigma {
                sigma: non_negative(&format!("{path}.sigma"), sigma)?,
            }
        }
    };
    let mut law = AnyLaw::Gradient(GradientLaw::new(rate, leakage).map_err(|e| rejected(path, e))?);
    if let Some(d0) = l.dead_zone {
        let d0 = non_negative(&format!("{path}.dead_zone"), d0)?;
        law = AnyLaw::DeadZone(Box::new(
            DeadZone::new(law, d0).map_err(|e| rejected(path, e))?,
        ));
    }
    if let Some(bound) = l.projection {
        let bound = positive(&format!("{path}.projection"), bound)?;
        law = AnyLaw::Projection(Box::new(
            Projection::new(law, bound).map_err(|e| rejected(path, e))?,
        ));
    }
    Ok(law)
}
