//! One diagnosis, three executors (`identify::session`): stage 2 run one task after the other
//! (the browser's worker alone), over rayon's threads (native, what `identify::diagnose` does)
//! and handed out to a pool — here threads, each holding its own base rebuilt from a copy of the
//! fit as a page's pool worker does, answering in whatever order they finish — gives the same
//! Diagnosis byte for byte as JSON. With a custom effect among the candidates, and on a link
//! campaign. Synthetic campaigns (samples.rs).
use inerter_lab::effects::Model;
use inerter_lab::identify::session::{Answer, Executor, Pool, Session, Task};
use inerter_lab::identify::{self, samples, Campaign, Diagnosis, DiagnosisBase};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};

/// Worker threads taking tasks from one queue: the first idle one takes the next task.
struct ThreadPool {
    tasks: Option<Sender<Task>>,
    answers: Receiver<Answer>,
    workers: usize,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl ThreadPool {
    fn new(workers: usize, campaign: &Campaign, model: &Model, base: &DiagnosisBase) -> ThreadPool {
        let (tasks, queue) = channel::<Task>();
        let queue = Arc::new(Mutex::new(queue));
        let (reply, answers) = channel();
        let threads = (0..workers)
            .map(|_| {
                let (queue, reply) = (queue.clone(), reply.clone());
                let (campaign, model, fit) = (campaign.clone(), model.clone(), base.fit.clone());
                std::thread::spawn(move || {
                    // What a pool worker receives: the campaign, the model and the base's fit.
                    let mine = DiagnosisBase::from_fit(&campaign, &model, None, fit);
                    loop {
                        let Ok(task) = queue.lock().unwrap().recv() else { return };
                        if reply.send(task.run(&mine)).is_err() {
                            return;
                        }
                    }
                })
            })
            .collect();
        ThreadPool { tasks: Some(tasks), answers, workers, threads }
    }
}

impl Pool for ThreadPool {
    fn workers(&self) -> usize {
        self.workers
    }
    fn send(&mut self, task: Task) {
        self.tasks.as_ref().unwrap().send(task).unwrap();
    }
    fn recv(&mut self) -> Option<Answer> {
        self.answers.recv().ok()
    }
}

impl Drop for ThreadPool {
    fn drop(&mut self) {
        self.tasks = None;
        for t in self.threads.drain(..) {
            t.join().unwrap();
        }
    }
}

fn on(executor: &str, c: &Campaign, model: &Model) -> Diagnosis {
    let base = DiagnosisBase::new(c, model, None, &mut |_, _| {});
    match executor {
        "serial" => Session::new(base).run(Executor::Serial, &mut |_, _| {}),
        "rayon" => Session::new(base).run(Executor::Rayon, &mut |_, _| {}),
        "pool" => {
            let mut pool = ThreadPool::new(3, c, model, &base);
            Session::new(base).run(Executor::Pool(&mut pool), &mut |_, _| {})
        }
        _ => unreachable!(),
    }
}

fn json(d: &Diagnosis) -> String {
    serde_json::to_string(d).unwrap()
}

#[test]
fn every_executor_gives_the_diagnosis() {
    let c = samples::campaign("mystery-a").expect("sample");
    let model = Model::parse_with("paper", &["gas=k*x+k3*x^3, k3~1e7".to_string()]).unwrap();
    let whole = identify::diagnose(&c, &model, None, &mut |_, _| {});
    assert!(whole.candidates.iter().any(|k| k.effect == "gas"), "the custom effect is a candidate");
    for executor in ["serial", "rayon", "pool"] {
        let d = on(executor, &c, &model);
        assert!(json(&d) == json(&whole), "{executor}: the diagnosis differs:\n{}\nvs\n{}", d.verdict, whole.verdict);
    }
}

#[test]
fn the_pool_gives_the_diagnosis_on_a_link_campaign() {
    let c = samples::campaign("mystery-g").expect("sample");
    let model = Model::parse("paper").unwrap();
    let whole = identify::diagnose(&c, &model, None, &mut |_, _| {});
    assert!(json(&on("pool", &c, &model)) == json(&whole));
}

/// The comparison above sees a difference: a session whose candidates were fitted by a worker
/// holding another campaign (what the pool's campaign version guards against) gives another
/// diagnosis.
#[test]
fn an_answer_from_another_campaign_changes_the_diagnosis() {
    let model = Model::parse("paper").unwrap();
    let c = samples::campaign("mystery-b").expect("sample");
    let whole = identify::diagnose(&c, &model, None, &mut |_, _| {});
    let other = DiagnosisBase::new(&samples::campaign("mystery-h").expect("sample"), &model, None, &mut |_, _| {});
    let mut s = Session::new(DiagnosisBase::new(&c, &model, None, &mut |_, _| {}));
    assert_eq!(s.candidate_count(), other.candidates().len());
    let mut tasks = Vec::new();
    while let Some(t) = s.next_task() {
        tasks.push(t);
    }
    for t in tasks {
        s.receive(t.run(if t == Task::Candidate(0) { &other } else { s.base() }));
    }
    assert!(s.done());
    assert!(json(&s.finish(&mut |_, _| {})) != json(&whole));
}
