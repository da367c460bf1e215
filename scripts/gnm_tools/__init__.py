"""The GNM Python tools as a library; the programs that use it are the entry points in scripts/.

Network and data:
    model           the GNM network in PyTorch (the authors' layout and state-dict names)
    checkpoint      reads the authors' checkpoints and this project's; writes this project's
    preprocess      image preprocessing of a bundle: the authors' libraries and the spec
    network_input   uint8 frames -> normalised network tensors (training and evaluation)
    dataset         datasets in the authors' format: loading, validation, caching
    sampling        training batches from loaded splits, and the fixed evaluation set
    dataset_cli     gnm_dataset.py's check and synth commands
Bundles:
    export          checkpoint -> ONNX bundle with the OpenCV parity check (export_gnm.py)
    opencv_bundle   a bundle's graphs run in OpenCV DNN as the C++ runtime runs them
    reference_outputs  PyTorch answers on images for the C++ parity tests (reference_outputs.py)
Training and evaluation:
    train_options   train.py's command line
    batches         batch indices -> augmented network tensors (InputMaker)
    training        the training loop: checkpoints, resume, evaluation, export (train.py)
    evaluation      offline scores of a checkpoint or bundle (eval_offline.py)
    photometric     light drawn apart for the context and the goal; the relit evaluation
    distributed     data-parallel plumbing on torch.distributed
    loader          step-indexed batches, in process or in DataLoader workers
    progress        the progress bar; omp: the OpenMP wait policy
    dagger          DAgger rounds: collect with the model, label, retrain (dagger.py)
    torchrun        torchrun that works on Debian 12 (gnm_torchrun.py)
Test fixtures and measurements:
    authors_checkpoint  random checkpoints saved as the authors' code saves them
                        (make_authors_checkpoint.py)
    fixture_images  deterministic test pictures (make_test_images.py)
    bench_latency   PyTorch vs OpenCV DNN latency (bench_gnm.py)
    bench_step      training-step time per model size (bench_train_step.py)
    run_plot        a run's log.jsonl drawn to curves.png (plot_run.py)

Modules import each other only downwards (scripts/tests/test_package_imports.py checks that the
graph has no cycle) and never import an entry point; the entry points put scripts/ on sys.path
by being run from there.
"""

import os

SCRIPTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
"""scripts/: the entry points that dagger and bench_latency run as programs (never imported)."""
