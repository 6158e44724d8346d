//! `evoi`: solve a domain file, choose a query for it, or elicit the operator's reward with a
//! person (or a simulated operator) answering a sequence of queries.

use std::io::{self, BufRead, Write};

mod args;
mod cli;

use cli::{Cli, Command, parse};

use anyhow::Context as _;
use args::{Format, load_domain, parse_belief, parse_candidate};
use clap::CommandFactory as _;
use evoi_cli::{
    Operator, Style, choose, elicit, flag_error, likely_path, render, reward_panels, runner, state_path,
};
use evoi_methods::{QueryKind, Settings, describe_operator};
use evoi_policy_query::Criterion;
use evoi_session::{QueryRecord, Session, SessionSettings, TranscriptFile};
use evoi_study::{SimulateOptions, StudyFiles, check_study_dir, simulate, summarise};

/// Prints an error as its message and causes, one line; a stack backtrace only when
/// `EVOI_BACKTRACE` is set (not whenever `RUST_BACKTRACE` is, as many machines have it).
fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            if std::env::var_os("EVOI_BACKTRACE").is_some() {
                eprintln!("\n{}", e.backtrace());
            }
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> anyhow::Result<()> {
    let cli = parse();
    let stdout = io::stdout();
    let mut out = stdout.lock();
    match cli.command {
        Command::Simulate {
            file,
            k,
            methods,
            rounds,
            seeds,
            seed,
            operator,
            threads,
            out: dir,
            interval,
            shard,
            merge,
            rank,
            method_args,
        } => {
            let domain = load_domain(&file)?;
            let n = domain.model().num_candidates();
            let mut options = SimulateOptions::defaults(k, method_args.apply(Settings::default()), n);
            options.session.ranked_answers = rank;
            if operator != "all" {
                options.truths = vec![parse_candidate(&operator, "all")?];
            }
            options.session.rounds = rounds.unwrap_or(options.session.rounds);
            options.methods.clone_from(&methods);
            (options.seeds, options.seed) = (seeds, seed);
            let runner = evoi_cli::runner(&domain, options.session.options.validate().map_err(flag_error)?);
            // One line per kind of question the methods ask: "about equal" is in each kind's units.
            let kinds: Vec<QueryKind> = [QueryKind::Policy, QueryKind::Trajectory]
                .into_iter()
                .filter(|&kind| methods.iter().any(|m| m.kind() == kind))
                .collect();
            let operators = kinds
                .iter()
                .map(|&kind| Ok((kind, runner.operator_model(kind)?)))
                .collect::<anyhow::Result<Vec<_>>>()?;
            let sessions = shard.map_or(options.sessions(), |s| s.share(options.sessions()));
            let bar = indicatif::ProgressBar::new(sessions.min(u64::MAX.into()) as u64);
            bar.set_style(indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} sessions, eta {eta}",
            )?);
            let threads =
                threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get()));
            let key = evoi_study::study_key(domain.model().digest(), &options);
            if let Some(shard) = shard {
                let rows = evoi_study::simulate_shard(&domain, &options, shard, threads, &|| bar.inc(1))?;
                bar.finish_and_clear();
                let path = evoi_study::write_shard(&dir, shard, &evoi_study::shard_csv(shard, &key, &rows))?;
                let sessions = rows.iter().filter(|(_, r)| r.round == 0).count();
                writeln!(out, "Shard {shard}: {sessions} sessions; wrote {}", path.display())?;
                return Ok(());
            }
            check_study_dir(&dir)?;
            let rows = if merge.is_empty() {
                simulate(&domain, &options, threads, &|| bar.inc(1))?
            } else {
                evoi_study::merge_shards(&merge, &key, &options, domain.model().num_candidates())?
            };
            bar.finish_and_clear();
            let summary = summarise(&rows, &options, interval);
            StudyFiles::new(&rows, &summary, domain.name(), k)?.write(&dir)?;
            for (kind, operator) in &operators {
                let what = match kind {
                    QueryKind::Policy => "plans",
                    QueryKind::Trajectory => "paths",
                };
                writeln!(
                    out,
                    "Simulated operators, asked about {what}: {}.",
                    describe_operator(operator, *kind)
                )?;
            }
            evoi_cli::study_summary(
                &mut out,
                &summary,
                domain.model().candidate_optima()?,
                options.session.rounds,
            )?;
            writeln!(
                out,
                "Wrote {}, {}, {} and {}",
                dir.join("simulate.csv").display(),
                dir.join("simulate-summary.csv").display(),
                dir.join("simulate-paired.csv").display(),
                dir.join("simulate.svg").display()
            )?;
        }
        Command::Serve { file, resume, host, port, session, max_sessions, idle_minutes } => {
            let domain = load_domain(&file)?;
            let (settings, resume) = match resume {
                Some(path) => {
                    let transcript = TranscriptFile::read(&path)?;
                    (session.resumed(&transcript)?, Some(transcript))
                }
                None => (session.settings(&domain), None),
            };
            let options = evoi_serve::ServeOptions {
                settings,
                resume,
                max_sessions,
                idle: std::time::Duration::from_secs(idle_minutes.saturating_mul(60)),
            };
            let app =
                evoi_serve::App::new(&domain, options, evoi_serve::new_token()?).map_err(|e| match e {
                    evoi_serve::ServeError::Session(e) => flag_error(e),
                    evoi_serve::ServeError::NoSessions => {
                        anyhow::anyhow!("--max-sessions 0: the server needs room for one session")
                    }
                    evoi_serve::ServeError::NoIdleTime => {
                        anyhow::anyhow!("--idle-minutes 0: every session would expire between two requests")
                    }
                    other => other.into(),
                })?;
            evoi_serve::serve(&app, &host, port, &mut out)?;
        }
        Command::Completions { shell } => {
            // Into memory first: clap_complete panics when its writer fails (a full disk, a
            // closed pipe); ours reports it.
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "evoi", &mut script);
            out.write_all(&script).and_then(|()| out.flush()).context("writing the completion script")?;
        }
        Command::Solve { file, format, show_rewards } => {
            let domain = load_domain(&file)?;
            let model = domain.model();
            let plan = model.optimal_for(model.prior())?.policy;
            let values = model.values(&plan)?;
            if let Format::Json = format {
                serde_json::to_writer_pretty(&mut out, &evoi_cli::solve_json(&domain, &plan, &values)?)?;
                writeln!(out)?;
                return Ok(());
            }
            if let Some(name) = &domain.name() {
                writeln!(out, "{name}")?;
            }
            writeln!(
                out,
                "The policy optimal under the prior (value {:.4}) is worth, under each candidate:",
                model.prior_value()?
            )?;
            for ((name, v), p) in
                domain.candidate_names().iter().zip(&values).zip(model.prior().probabilities())
            {
                writeln!(out, "  {name:<24} prior {p:.3}  value {v:.4}")?;
            }
            match evoi_cli::draw_plan(&domain, &plan, "most likely path", &Style::detect()) {
                Some(drawing) => {
                    write!(out, "{drawing}")?;
                    if show_rewards {
                        write!(out, "What the rewards mark:\n{}", reward_panels(&domain, &Style::detect()))?;
                    }
                }
                None => {
                    let path = likely_path(model.mdp(), &plan);
                    writeln!(out, "Most likely path: states {}", state_path(model.mdp(), &path))?;
                }
            }
        }
        Command::Query { file, k, method, seed, format, method_args } => {
            let options = method_args.apply(Settings::default()).validate().map_err(flag_error)?;
            let domain = load_domain(&file)?;
            let belief = domain.model().prior().clone();
            let chosen = choose(&runner(&domain, options), &belief, k, method, seed)
                .with_context(|| file.display().to_string())?;
            let r = &chosen.result;
            match format {
                Format::Json => {
                    let record = QueryRecord::new(&domain, &belief, r, chosen.seconds)?;
                    serde_json::to_writer_pretty(&mut out, &record)?;
                    writeln!(out)?;
                    if let Some(note) = r.fewer_note() {
                        eprintln!("evoi: {note}");
                    }
                }
                Format::Text => {
                    write!(out, "{}", render(&domain, r, &Style::detect()))?;
                    if let Some(note) = r.fewer_note() {
                        writeln!(out, "{note}")?;
                    }
                    let eus = r.eus.map_or_else(|| "-".to_string(), |e| format!("{e:.6}"));
                    writeln!(
                        out,
                        "EUS {eus}, EPU {:.6}, EVOI {:.6} (value without asking {:.6}), chosen in {:.4} s",
                        r.epu, r.evoi, r.value_without_asking, chosen.seconds
                    )?;
                    writeln!(
                        out,
                        "These numbers are for {}.",
                        describe_operator(&r.operator, r.method.kind())
                    )?;
                    if let (Some(bound), Some(gap)) = (r.epu_upper_bound, r.relative_gap()) {
                        writeln!(
                            out,
                            "No {}-option policy query has EPU above {bound:.6} (relative gap {gap:.2e})",
                            r.num_options()
                        )?;
                    }
                    if let (Some(bound), Some(fraction)) = (r.evoi_upper_bound(), r.certified_fraction()) {
                        writeln!(
                            out,
                            "This question is worth {:.6} to the robot; no question of at most {} options is worth more than {bound:.6}, so it gets at least {:.1}% of the best.",
                            r.evoi,
                            r.asked_for,
                            // Rounded down: a guarantee is never shown above what holds.
                            (1000.0 * fraction).floor() / 10.0
                        )?;
                    }
                    if let Some(choice) = &r.backend {
                        writeln!(out, "Greedy steps: {}.", choice.reason)?;
                    }
                    if let Some(start) = r.noiseless_built_epu {
                        writeln!(
                            out,
                            "Built for this operator: EPU {:.6}; the method's own query, before it was built for her, would have EPU {start:.6} under her (--objective noiseless asks that one).",
                            r.epu
                        )?;
                    }
                    if let Some(value) = r.criterion_value {
                        let unit = match r.method.criterion() {
                            Some(Criterion::VolumeRemoval) => "of belief mass",
                            Some(Criterion::MaxRegret) => "in units of value",
                            _ => "nats",
                        };
                        writeln!(
                            out,
                            "Its {} criterion is {value:.6} {unit} (the EVOI above is exact).",
                            r.method
                        )?;
                    }
                }
            }
        }
        Command::Elicit {
            file,
            operator,
            belief,
            resume,
            show_rewards,
            transcript,
            overwrite,
            rank,
            session,
        } => {
            if file.as_os_str() == "-" && operator.as_deref().is_none_or(|o| o == "human") && resume.is_none()
            {
                anyhow::bail!(
                    "elicit -: the domain comes from standard input, so a person cannot answer there; \
                     give the file's path, or a simulated --operator candidate:I"
                );
            }
            let domain = load_domain(&file)?;
            let simulated = operator
                .as_deref()
                .filter(|o| *o != "human")
                .map(|o| parse_candidate(o, "human"))
                .transpose()?;
            if rank && simulated.is_none() && resume.is_none() {
                anyhow::bail!(
                    "--rank: a simulated --operator candidate:I ranks; a person may rank without it"
                );
            }
            let (mut session, path) = match &resume {
                Some(path) => {
                    if belief.is_some() {
                        anyhow::bail!(
                            "--belief and --resume: a resumed session starts from its transcript's belief; give one of them"
                        );
                    }
                    let saved = TranscriptFile::read(path)?;
                    let settings = session.resumed(&saved)?;
                    if rank && !saved.settings.ranked_answers {
                        anyhow::bail!(
                            "--resume: --rank contradicts the transcript, whose simulated operator picks one option; \
                             leave --rank out to continue the session as it was made"
                        );
                    }
                    let shown = |t: Option<usize>| {
                        t.map_or_else(|| "human".to_string(), |t| format!("candidate:{t}"))
                    };
                    if operator.is_some() && simulated != saved.simulated_operator {
                        anyhow::bail!(
                            "--resume: --operator {} contradicts the transcript, which was made with --operator {}; \
                             leave --operator out to continue the session as it was made",
                            shown(simulated),
                            shown(saved.simulated_operator)
                        );
                    }
                    if file.as_os_str() == "-" && saved.simulated_operator.is_none() {
                        anyhow::bail!(
                            "elicit - --resume: the transcript was answered by a person, who cannot answer on the \
                             standard input that carries the domain; give the file's path"
                        );
                    }
                    let mut resumed = Session::resume(&domain, &saved).context("--resume")?;
                    resumed.set_limits(settings.rounds, settings.min_evoi).map_err(flag_error)?;
                    (resumed, transcript.clone().or_else(|| resume.clone()))
                }
                None => {
                    let settings = SessionSettings { ranked_answers: rank, ..session.settings(&domain) };
                    let start = match &belief {
                        Some(b) => parse_belief(b, domain.model().num_candidates())?,
                        None => domain.model().prior().clone(),
                    };
                    let mut new = Session::new(&domain, settings, start).map_err(flag_error)?;
                    if let Some(truth) = simulated {
                        new = new.with_simulated_operator(truth).context("--operator")?;
                    }
                    (new, transcript.clone())
                }
            };
            let file_out = path
                .as_deref()
                .map(|p| TranscriptFile::new(p, &session.transcript(), overwrite))
                .transpose()?;
            let stdin = io::stdin();
            let mut op: Operator<Box<dyn BufRead>, Box<dyn Write>> = match session.simulated_operator() {
                None => Operator::Human { input: Box::new(stdin.lock()), output: Box::new(io::stdout()) },
                Some(_) => Operator::Simulated,
            };
            elicit(&mut session, file_out.as_ref(), &mut op, &Style::detect(), show_rewards, &mut out)
                .with_context(|| file.display().to_string())?;
        }
    }
    Ok(())
}
