//! The page in headless Chromium: `evoi serve` on the courtyard example, two rounds answered by
//! mouse clicks and one undo, the belief the page shows against the library's, the toggles,
//! the final plan and the transcript link, and a screenshot; and a ranking clicked on rock
//! collection's three plans.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use evoi_domain_file::load;
use evoi_methods::Asked;
use evoi_query::Ranking;
use evoi_session::{Answered, Reply, Session, Status};
use serde_json::Value;

use super::cdp::{Browser, find_chromium};
use super::common::example;
use super::options_of;
use super::ranking::{greedy_of_three, own_order};

/// `evoi serve`, killed when dropped.
struct Served(Child);

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `evoi serve FILE ARGS` on a free port, and the address it prints. The rest of its output is
/// read on, so that it never writes to a closed pipe.
fn serve(file: &std::path::Path, args: &[&str]) -> (Served, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_evoi"))
        .args(["serve", file.to_str().expect("UTF-8"), "--port", "0"])
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("evoi serve starts");
    let stdout = child.stdout.take().expect("piped");
    let served = Served(child);
    let mut lines = BufReader::new(stdout).lines().map_while(Result::ok);
    let url = lines
        .find_map(|l| l.split_whitespace().find(|w| w.starts_with("http://")).map(str::to_string))
        .expect("evoi serve prints its address");
    std::thread::spawn(move || lines.for_each(drop));
    (served, url)
}

/// The belief the page shows: per bar, the candidate, its probability in full (`data-p`) and
/// as printed.
fn page_belief(browser: &mut Browser) -> Vec<(usize, f64, String)> {
    let rows = browser
        .eval(
            "[...document.querySelectorAll('#belief .bar-row')].map(r => \
             [Number(r.dataset.candidate), r.dataset.p, r.querySelector('.p').textContent])",
        )
        .expect("the belief bars");
    rows.as_array()
        .expect("a list")
        .iter()
        .map(|r| {
            let candidate = r[0].as_u64().expect("a candidate") as usize;
            let p: f64 = r[1].as_str().expect("data-p").parse().expect("a number");
            (candidate, p, r[2].as_str().expect("text").to_string())
        })
        .collect()
}

fn assert_belief(browser: &mut Browser, expected: &[f64], when: &str) {
    let shown = page_belief(browser);
    assert_eq!(shown.len(), expected.len(), "{when}: one bar per candidate");
    for (candidate, p, text) in shown {
        assert_eq!(p.to_bits(), expected[candidate].to_bits(), "{when}: candidate {candidate}'s probability");
        assert_eq!(text, format!("{:.3}", expected[candidate]), "{when}: candidate {candidate} as printed");
    }
    let error = browser.eval("document.getElementById('error').hidden").expect("the error line");
    assert_eq!(error, Value::Bool(true), "{when}: the page shows no error");
}

fn ready(browser: &mut Browser, round: &str) {
    browser
        .wait_for(
            &format!("document.body.dataset.state === 'ready' && document.body.dataset.round === '{round}'"),
            Duration::from_secs(120),
        )
        .unwrap_or_else(|e| panic!("{e}"));
}

/// Needs Chromium, so it is ignored by plain `cargo test` (which lists it as ignored) and run
/// by `cargo xtask test`, which installs Chromium when it can; by hand: `cargo test -p evoi-cli
/// --test cli -- --ignored serve::browser`.
#[test]
#[ignore = "needs Chromium: cargo xtask test runs it"]
fn two_rounds_and_an_undo_clicked_in_headless_chromium_show_the_librarys_beliefs() {
    let chromium = find_chromium().unwrap_or_else(|| {
        panic!("the browser test needs Chromium: install Debian's `chromium` (cargo xtask test does when root) or set EVOI_CHROMIUM")
    });
    let file = example("custom-world.toml");
    let (_served, url) = serve(&file, &["--beta", "1"]);
    assert!(url.starts_with("http://127.0.0.1:") && url.contains("/?token="), "{url}");

    // The library's session with the same settings, answered alike.
    let domain = load(&file).expect("the example loads");
    let mut library =
        Session::new(&domain, options_of(&domain, 2, Some(1.0)), domain.model().prior().clone())
            .expect("a library session");

    let tmp = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let profile = tmp.join(format!("chromium-profile-{}", std::process::id()));
    let mut browser = Browser::launch(&chromium, &profile, 1280, 900).unwrap_or_else(|e| panic!("{e}"));
    browser.navigate(&url).expect("the page opens");
    ready(&mut browser, "1");
    assert_eq!(library.advance().expect("a question"), Status::Asking);
    assert_belief(&mut browser, library.belief().probabilities(), "at the start");
    let evoi = |b: &mut Browser| -> f64 {
        b.eval("Number(document.getElementById('evoi-line').dataset.evoi)")
            .expect("EVOI")
            .as_f64()
            .expect("a number")
    };
    assert_eq!(evoi(&mut browser), library.question().expect("open").result.evoi);
    // The numbers in the library's plain words.
    let line = browser.eval("document.getElementById('evoi-line').textContent").expect("the line");
    assert_eq!(line, Value::from(library.question().expect("open").worth()));
    let options = library.question().expect("open").options();
    let drawn = browser.eval("document.querySelectorAll('#options svg polyline').length").expect("paths");
    assert_eq!(drawn, Value::from(options), "one path per option, side by side");
    // Each option's cells are labelled with the steps that enter them, in the order visited.
    let Asked::Trajectories { query, .. } = &library.question().expect("open").result.asked else {
        panic!("the courtyard's default method asks about paths")
    };
    let geometry = domain.geometry().expect("a grid");
    for (j, t) in query.trajectories.iter().enumerate() {
        let mut labels: Vec<(evoi_grid::Cell, Vec<String>)> = Vec::new();
        for (i, s) in t.states().enumerate() {
            let cell = geometry.cell(s);
            match labels.iter_mut().find(|(c, _)| *c == cell) {
                Some((_, steps)) => steps.push((i + 1).to_string()),
                None => labels.push((cell, vec![(i + 1).to_string()])),
            }
        }
        let expected: Vec<String> = labels.into_iter().map(|(_, steps)| steps.join(",")).collect();
        let shown = browser
            .eval(&format!(
                "[...document.querySelectorAll('#option-{} svg text.step')].map(t => t.textContent)",
                j + 1
            ))
            .expect("step labels");
        assert_eq!(shown, serde_json::json!(expected), "option {}'s steps", j + 1);
        // Its moves in the library's words, slips named.
        let moves = browser
            .eval(&format!("document.querySelector('#option-{} .moves').textContent", j + 1))
            .expect("moves");
        let words = evoi_domain::move_words(&domain, t).join(", ");
        assert_eq!(moves, Value::from(format!("moves: {words}")), "option {}'s moves", j + 1);
        // Each label, and the start's S, sits in its cell: the cell under its middle.
        let placed = browser
            .eval(&format!(
                "(() => {{ const svg = document.querySelector('#option-{} svg'); \
                 const cell = (t) => {{ const b = t.getBBox(); const x = b.x + b.width / 2, y = b.y + b.height / 2; \
                 const r = [...svg.querySelectorAll('rect.cell')].find(r => {{ const c = r.getBBox(); \
                 return x >= c.x && x < c.x + c.width && y >= c.y && y < c.y + c.height; }}); \
                 return r ? [Number(r.dataset.x), Number(r.dataset.y)] : null; }}; \
                 return [cell(svg.querySelector('text.start')), ...[...svg.querySelectorAll('text.step')].map(cell)]; }})()",
                j + 1
            ))
            .expect("positions");
        let mut cells = vec![geometry.cell(query.start)];
        for s in t.states() {
            if !cells[1..].contains(&geometry.cell(s)) {
                cells.push(geometry.cell(s));
            }
        }
        let cells: Vec<[usize; 2]> = cells.iter().map(|c| [c.x, c.y]).collect();
        assert_eq!(placed, serde_json::json!(cells), "option {}: the start, then each labelled cell", j + 1);
    }

    // The toggles redraw: overlaid options in one drawing, and cells shaded by a candidate's reward.
    browser.click("input[name=layout][value=overlay]").expect("the layout toggle");
    let overlaid =
        browser.eval("document.querySelectorAll('#option-all svg polyline').length").expect("overlay");
    assert_eq!(overlaid, Value::from(options));
    let fills = "[...document.querySelector('#options svg').querySelectorAll('rect.cell')].map(r => r.getAttribute('fill')).join()";
    let by_features = browser.eval(fills).expect("fills");
    browser.click("input[name=shade][value=rewards]").expect("the shading toggle");
    assert_ne!(browser.eval(fills).expect("fills"), by_features, "shading by rewards changes the cells");
    browser.click("input[name=layout][value=side]").expect("the layout toggle");
    browser.click("input[name=shade][value=features]").expect("the shading toggle");
    assert_eq!(browser.eval(fills).expect("fills"), by_features, "back to the features' shading");

    // Round 1: option 1; round 2: option 2; each by a mouse click on its button.
    for (round, j) in [(1usize, 0usize), (2, 1)] {
        browser.click(&format!("#answer-{}", j + 1)).expect("an answer button");
        library.answer(Reply::Option(j)).expect("answered");
        let after = library.belief().clone();
        let next = match library.advance().expect("the next question") {
            Status::Asking => (round + 1).to_string(),
            Status::Stopped => "done".into(),
        };
        ready(&mut browser, &next);
        assert_belief(&mut browser, after.probabilities(), &format!("after round {round}"));
    }
    let history = "[...document.querySelectorAll('#history li')].map(l => l.textContent)";
    let answered = browser.eval(history).expect("history");
    assert_eq!(answered, serde_json::json!(["Round 1: path 1", "Round 2: path 2"]));

    // Undo: the belief after round 1, and round 2's question again.
    browser.click("#undo").expect("the undo button");
    library.undo().expect("a round to undo");
    ready(&mut browser, "2");
    assert_belief(&mut browser, library.belief().probabilities(), "after the undo");
    assert_eq!(evoi(&mut browser), library.question().expect("reopened").result.evoi);
    let shot = tmp.join("evoi-serve.png");
    let png = browser.screenshot(&shot).expect("a screenshot");
    assert!(png.starts_with(b"\x89PNG") && png.len() > 20_000, "a PNG of the page ({} bytes)", png.len());
    if let Some(copy) = std::env::var_os("EVOI_SCREENSHOT") {
        std::fs::write(copy, &png).expect("the screenshot's copy");
    }

    // Another tab answers round 2 first. This page's click, sent for round 2, is refused (409)
    // with the session as it is now (round 3's question, or its end), which the page shows with
    // the reason; nothing of its own is recorded. Undo takes back the other tab's answer.
    let other_tab = "fetch(`/api/sessions/${Object.values(sessionStorage)[0]}/answer`, { method: 'POST', \
         headers: { 'X-Evoi-Token': new URLSearchParams(location.search).get('token'), 'Content-Type': 'application/json' }, \
         body: JSON.stringify({ answer: 1, round: 2 }) }).then(r => r.status)";
    assert_eq!(browser.eval(other_tab).expect("the other tab's answer"), Value::from(200));
    browser.click("#answer-2").expect("an answer button");
    browser
        .wait_for(
            "document.body.dataset.state === 'ready' && ['3', 'done'].includes(document.body.dataset.round)",
            Duration::from_secs(120),
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let error = browser.eval("document.getElementById('error').textContent").expect("the error line");
    assert!(error.as_str().is_some_and(|e| e.contains("round 2, which was answered meanwhile")), "{error}");
    assert_eq!(
        browser.eval(history).expect("history"),
        serde_json::json!(["Round 1: path 1", "Round 2: path 1"]),
        "the other tab's answer, not this page's"
    );
    let stale_shot = tmp.join("evoi-serve-stale.png");
    let png = browser.screenshot(&stale_shot).expect("a screenshot");
    if let Some(copy) = std::env::var_os("EVOI_STALE_SCREENSHOT") {
        std::fs::write(copy, &png).expect("the screenshot's copy");
    }
    browser.click("#undo").expect("the undo button");
    ready(&mut browser, "2");
    assert_belief(&mut browser, library.belief().probabilities(), "after undoing the other tab's answer");

    // Finish: the final plan is drawn, and the transcript link downloads the session.
    browser.click("#finish").expect("the finish button");
    ready(&mut browser, "done");
    let plan = browser.eval("document.querySelectorAll('#plan svg polyline').length").expect("the plan");
    assert_eq!(plan, Value::from(1));
    assert_eq!(browser.eval(history).expect("history"), serde_json::json!(["Round 1: path 1"]));
    let transcript = browser
        .eval("fetch(document.getElementById('download').href).then(r => r.json())")
        .expect("the transcript");
    assert_eq!(transcript["schema"], "evoi-transcript/2");
    assert_eq!(transcript["rounds"].as_array().map(Vec::len), Some(1));
    assert_eq!(transcript["final_belief"], serde_json::json!(library.belief().probabilities()));

    // A new session starts from the prior, at its first question; the finished one is closed.
    let stored = "Object.keys(sessionStorage).map(k => sessionStorage.getItem(k)).join()";
    let old = browser.eval(stored).expect("the stored session");
    browser.click("#again").expect("the new-session button");
    ready(&mut browser, "1");
    let new = browser.eval(stored).expect("the stored session");
    assert!(old.as_str().is_some_and(|o| o.len() == 16) && new != old, "{old} then {new}");
    let gone = browser
        .eval(&format!(
            "fetch('/api/sessions/{}', {{ headers: {{ 'X-Evoi-Token': new URLSearchParams(location.search).get('token') }} }}).then(r => r.status)",
            old.as_str().unwrap_or_default()
        ))
        .expect("the old session's status");
    assert_eq!(gone, Value::from(404), "the finished session was closed");
    assert_belief(&mut browser, domain.model().prior().probabilities(), "in a new session");
    assert_eq!(
        browser.eval("document.querySelectorAll('#history li').length").expect("history"),
        Value::from(0)
    );
}

/// A question of three plans ranked on the page by clicking two of them in order (the last is
/// implied), against the library's session answered with that ranking. Needs Chromium, as the
/// test above.
#[test]
#[ignore = "needs Chromium: cargo xtask test runs it"]
fn clicking_the_options_in_order_on_the_page_sends_the_ranking() {
    let chromium = find_chromium().unwrap_or_else(|| {
        panic!("the browser test needs Chromium: install Debian's `chromium` (cargo xtask test does when root) or set EVOI_CHROMIUM")
    });
    let file = example("rock-collection.toml");
    let (_served, url) = serve(&file, &["--k", "3", "--method", "greedy"]);
    let domain = load(&file).expect("the example loads");
    let mut library = Session::new(&domain, greedy_of_three(&domain), domain.model().prior().clone())
        .expect("a library session");
    assert_eq!(library.advance().expect("a question"), Status::Asking);

    let tmp = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let profile = tmp.join(format!("chromium-profile-ranking-{}", std::process::id()));
    let mut browser = Browser::launch(&chromium, &profile, 1900, 1200).unwrap_or_else(|e| panic!("{e}"));
    browser.navigate(&url).expect("the page opens");
    ready(&mut browser, "1");
    assert_eq!(
        browser.eval("document.getElementById('ranking').hidden").expect("the row"),
        Value::Bool(false)
    );
    // First an order no candidate gives (the noiseless operator's orders are each candidate's
    // own): not counted, the same question stays, and the page's order starts again.
    let question = library.question().expect("open").clone();
    let nobody = Ranking::all(3)
        .expect("orders")
        .into_iter()
        .find(|r| question.likelihoods(Reply::Ranking(*r)).expect("likelihoods").iter().all(|&l| l == 0.0))
        .expect("six orders, five candidates: one no candidate gives");
    let first: Vec<usize> = nobody.order().collect();
    browser.click(&format!("#rank-{}", first[0] + 1)).expect("a rank button");
    browser.click(&format!("#rank-{}", first[1] + 1)).expect("a rank button");
    ready(&mut browser, "1");
    let notice = browser.eval("document.getElementById('notice').textContent").expect("the notice");
    assert_eq!(notice, Value::from(Answered::NOT_COUNTED));
    let line = browser.eval("document.getElementById('rank-line').textContent").expect("the line");
    assert!(line.as_str().is_some_and(|l| l.starts_with("Or rank all 3")), "{line}");
    assert_eq!(
        browser.eval("document.querySelectorAll('#rank-buttons button').length").expect("buttons"),
        Value::from(3)
    );
    // The first two of candidate 0's order: the last is implied, and the ranking goes at once.
    let order = own_order(&library);
    browser.click(&format!("#rank-{}", order[0] + 1)).expect("a rank button");
    let line = browser.eval("document.getElementById('rank-line').textContent").expect("the line");
    assert_eq!(line, Value::from(format!("Your order so far, best first: plan {}. Next:", order[0] + 1)));
    browser.click(&format!("#rank-{}", order[1] + 1)).expect("a rank button");
    let reply = library.question().expect("open").ranking_reply(&order).expect("a ranking");
    assert_eq!(library.answer(reply).expect("answered"), Answered::Counted);
    let next = match library.advance().expect("the next question") {
        Status::Asking => "2",
        Status::Stopped => "done",
    };
    ready(&mut browser, next);
    assert_belief(&mut browser, library.belief().probabilities(), "after the ranking");
    let history = browser
        .eval("[...document.querySelectorAll('#history li')].map(l => l.textContent)")
        .expect("history");
    let names: Vec<String> = order.iter().map(|j| format!("plan {}", j + 1)).collect();
    assert_eq!(history, serde_json::json!([format!("Round 1: ranked {}", names.join(" > "))]));
    let shot = tmp.join("evoi-serve-ranking.png");
    let png = browser.screenshot(&shot).expect("a screenshot");
    if let Some(copy) = std::env::var_os("EVOI_RANKING_SCREENSHOT") {
        std::fs::write(copy, &png).expect("the screenshot's copy");
    }
}
