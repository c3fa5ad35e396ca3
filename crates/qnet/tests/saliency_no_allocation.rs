//! After the first map, a saliency map allocates nothing: its masks, blurred frames, batch of
//! perturbed observations and the network's acting buffers are all reused. (One test in this
//! binary, so that nothing else allocates while it counts.)

use alloc_count::allocations_during;
use qnet::{Head, NetSpec, QNet, Saliency, SaliencyConfig};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn a_saliency_map_allocates_nothing_after_the_first() {
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 64]))) > 0);
    let mut net = QNet::new(&NetSpec::tiny([4, 30, 30], Head::Standard), 3, 2).unwrap();
    let mut s = Saliency::new([4, 30, 30], SaliencyConfig::default()).unwrap();
    let a: Vec<u8> = (0..3600u32).map(|i| (i * 13 % 256) as u8).collect();
    let b: Vec<u8> = (0..3600u32).map(|i| (i * 29 % 256) as u8).collect();
    s.compute(&mut net, &a).unwrap();
    let first = s.coarse().to_vec();
    assert_eq!(allocations_during(|| s.compute(&mut net, &b).unwrap()), 0);
    assert_ne!(s.coarse(), &first[..], "another observation, another map");
}
