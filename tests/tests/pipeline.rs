//! Cross-crate checks: a domain file flows through every method with the orderings the theory
//! promises. (The README's example is the doc test of this crate's library.)

use evoi_domain_file::load;
use evoi_methods::{Method, MethodOptions, Runner};
use evoi_policy_query::{GreedyOptions, greedy, optimal};
use evoi_query::QuerySize;

#[test]
fn a_domain_file_through_every_method() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/domains/driving.toml");
    let domain = load(&path).unwrap();
    let (model, geometry) = (domain.model(), domain.geometry().unwrap());
    let k = QuerySize::new(2, 5).unwrap();
    let best = optimal(model, model.prior(), k).unwrap().query.evoi;
    let g = greedy(model, model.prior(), k, &GreedyOptions::default()).unwrap().query.evoi;
    assert!(best + 1e-9 >= g && g >= 0.0);
    let runner = Runner::new(model, Some(&geometry), MethodOptions::default());
    for method in Method::LISTED {
        let r = runner.run(method, model.prior(), k.get(), 5).unwrap();
        let tol = 1e-9 * best.abs().max(r.value_without_asking.abs());
        assert!(
            r.evoi >= -tol && r.evoi <= best + tol,
            "{method} EVOI {} vs optimal policy query {best}",
            r.evoi
        );
        if let Some(bound) = r.epu_upper_bound {
            assert!(bound >= r.epu - tol && bound + tol >= best + r.value_without_asking, "{method}");
        }
    }
}
