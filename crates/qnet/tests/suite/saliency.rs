//! The perturbation saliency map (Greydanus et al. 2018) against SciPy + PyTorch
//! (`tools/saliency_fixture.py`): the perturbed observations, the Q-values of all 289 of them,
//! the coarse 17x17 map and its 84x84 upsampling, on the Nature CNN.

use crate::common;

use common::{rel_error, Fixture, TOLERANCE};
use qnet::saliency::upsample;
use qnet::{Head, NetSpec, QNet, Saliency, SaliencyConfig};

#[test]
fn the_perturbation_map_matches_scipy_and_pytorch() {
    let f = Fixture::open("saliency.safetensors.zlib");
    let config = SaliencyConfig::default();
    assert_eq!(f.metadata["stride"], config.stride.to_string());
    assert_eq!(f.metadata["mask_sigma"].parse::<f64>().unwrap(), config.mask_sigma);
    assert_eq!(f.metadata["blur_sigma"].parse::<f64>().unwrap(), config.blur_sigma);
    let seed: u64 = f.metadata["seed"].parse().unwrap();
    let mut net = QNet::new(&NetSpec::nature(Head::Standard), 4, seed).unwrap();
    assert_eq!(
        &net.tensor("network.0.weight").unwrap()[..8],
        &f.f32("init_head.network.0.weight")[..],
        "the generator port drifted"
    );
    let obs = f.u8("obs");
    let mut saliency = Saliency::new([4, 84, 84], config).unwrap();
    assert_eq!(saliency.grid(), (17, 17));

    // The perturbed images: both sides compute them in f64 (the same kernel, reflect boundary
    // and order of operations as scipy) and round to f32 once, so they may differ by at most
    // one f32 rounding (an ulp, at most ε·|x|) where a last-bit difference of `exp` in the
    // kernel weights moves the f64 value across a rounding boundary.
    let mut ours = vec![0.0; 4 * 84 * 84];
    for pair in f.metadata["checked"].split(';') {
        let (r, c) = pair.split_once(',').unwrap();
        let (r, c): (usize, usize) = (r.parse().unwrap(), c.parse().unwrap());
        saliency.perturbed(&obs, r, c, &mut ours).unwrap();
        let reference = f.f32(&format!("perturbed_{r}_{c}"));
        let mut exact = 0;
        for (i, (&a, &b)) in ours.iter().zip(&reference).enumerate() {
            let bound = f32::EPSILON * b.abs().max(1.0);
            assert!((a - b).abs() <= bound, "perturbed ({r}, {c})[{i}]: {a} vs scipy's {b}");
            exact += usize::from(a == b);
        }
        eprintln!("perturbed ({r}, {c}): {exact} of {} values bit-equal to scipy's", ours.len());
        // It is a perturbation: near the centre the image is blurred, far away it is not.
        let centre = (r * 5) * 84 + c * 5;
        assert_ne!(ours[centre], f32::from(obs[centre]));
    }

    saliency.compute(&mut net, &obs).unwrap();
    let q_ref = f.f32("q");
    let ql_ref = f.f32("q_perturbed");
    // Q-values are held to the crate's PyTorch rule (relative to the largest |Q|: the f32
    // rounding of sums of ~3,000 products taken in other orders).
    assert!(rel_error(saliency.q_values(), &q_ref) <= TOLERANCE);
    let mut ql = vec![0.0; ql_ref.len()];
    let mut perturbed = vec![0.0; 289 * 4 * 84 * 84];
    for (k, out) in perturbed.chunks_exact_mut(4 * 84 * 84).enumerate() {
        saliency.perturbed(&obs, k / 17, k % 17, out).unwrap();
    }
    net.q_values_f32(&perturbed, 289, &mut ql).unwrap();
    let e_q = rel_error(&ql, &ql_ref);
    eprintln!("Q of the perturbed observations: max rel error {e_q:.2e}");
    assert!(e_q <= TOLERANCE, "{e_q:e}");

    // S = ½ Σ_a d_a², d = Q(I) − Q(Φ). With each Q-value within e = TOLERANCE · max|Q| of
    // PyTorch's, each d_a is within 2e, so S is within Σ_a (|d_a|·2e + 2e²), plus the final f32
    // rounding of S (ε·S).
    let scale = q_ref.iter().chain(&ql_ref).fold(0.0f64, |m, &v| m.max(f64::from(v).abs()));
    let e = TOLERANCE * scale;
    let coarse_ref = f.f32("coarse");
    let mut worst = 0.0f64;
    let mut bounds = Vec::with_capacity(289);
    for (k, (&s, &s_ref)) in saliency.coarse().iter().zip(&coarse_ref).enumerate() {
        let d = (0..4).map(|a| f64::from(q_ref[a]) - f64::from(ql_ref[k * 4 + a]));
        let bound = d.map(|d| d.abs() * 2.0 * e + 2.0 * e * e).sum::<f64>()
            + f64::from(f32::EPSILON) * f64::from(s_ref);
        let diff = (f64::from(s) - f64::from(s_ref)).abs();
        assert!(diff <= bound, "S at location {k}: {s:e} vs PyTorch's {s_ref:e} (bound {bound:e})");
        worst = worst.max(diff / bound);
        bounds.push(bound);
    }
    eprintln!("coarse map: worst difference {worst:.2e} of its bound");
    // The map is not flat: the location that matters most is clearly the most salient here too.
    let argmax = |v: &[f32]| (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    assert_eq!(argmax(saliency.coarse()), argmax(&coarse_ref));

    // Upsampling: the fixture's coarse map through ours gives numpy's np.interp result up to
    // the f32 rounding of each side (f64 interpolation in both).
    let mut up = vec![0.0; 84 * 84];
    upsample(&coarse_ref, 17, 17, 5, 84, 84, &mut up);
    let map_ref = f.f32("map");
    for (i, (&a, &b)) in up.iter().zip(&map_ref).enumerate() {
        assert!((a - b).abs() <= 2.0 * f32::EPSILON * b.abs(), "map[{i}]: {a} vs numpy's {b}");
    }
    // And our own map is the upsampling of our coarse map, so within the largest S bound.
    let most = bounds.iter().fold(0.0f64, |m, &b| m.max(b));
    for (&a, &b) in saliency.map().iter().zip(&map_ref) {
        assert!((f64::from(a) - f64::from(b)).abs() <= most + 2.0 * f64::from(f32::EPSILON * b));
    }
}

#[test]
fn bad_shapes_are_refused_with_the_expected_sizes() {
    let mut net = QNet::new(&NetSpec::tiny([4, 20, 20], Head::Standard), 3, 0).unwrap();
    let mut s = Saliency::new([4, 20, 20], SaliencyConfig::default()).unwrap();
    let e = s.compute(&mut net, &[0; 10]).unwrap_err().to_string();
    assert!(e.contains("expected 1600"), "{e}");
    let mut other = Saliency::new([4, 84, 84], SaliencyConfig::default()).unwrap();
    let e = other.compute(&mut net, &[0; 4 * 84 * 84]).unwrap_err().to_string();
    assert!(e.contains("[4, 20, 20]"), "{e}");
    let zero = SaliencyConfig { stride: 0, ..SaliencyConfig::default() };
    assert!(Saliency::new([4, 20, 20], zero).is_err());
    let wide = SaliencyConfig { mask_sigma: f64::NAN, ..SaliencyConfig::default() };
    assert!(Saliency::new([4, 20, 20], wide).is_err());
}

/// A batched map equals the one computed a location at a time: the batch size only groups
/// the forward passes.
#[test]
fn the_batch_size_does_not_change_the_map() {
    let mut net = QNet::new(&NetSpec::tiny([4, 20, 20], Head::Dueling), 3, 1).unwrap();
    let obs: Vec<u8> = (0..1600u32).map(|i| (i * 37 % 251) as u8).collect();
    let mut maps = Vec::new();
    for batch in [1, 7, 64] {
        let mut s =
            Saliency::new([4, 20, 20], SaliencyConfig { batch, ..SaliencyConfig::default() })
                .unwrap();
        s.compute(&mut net, &obs).unwrap();
        assert_eq!(s.grid(), (4, 4));
        assert!(s.coarse().iter().any(|&v| v > 0.0));
        maps.push(s.coarse().to_vec());
    }
    assert_eq!(maps[0], maps[1]);
    assert_eq!(maps[0], maps[2]);
}
