"""Tuning and comparison campaigns: ``scripts/fly tune`` and ``scripts/fly compare``.

* :mod:`quadsim.campaign.flights` -- a campaign's flights, their cache (resume) and where they fly
  (in this process or on Dask, through the sweep's workers);
* :mod:`quadsim.campaign.tune` -- every controller's gains by one optimizer (Optuna TPE) and one
  budget on the ``train_*`` scenarios;
* :mod:`quadsim.campaign.compare` -- the held-out comparison over many seeds, default and tuned
  gains, with the verdicts on the paper's claims;
* :mod:`quadsim.campaign.stats` -- bootstrap intervals, paired Wilcoxon tests, win rates, Holm.
"""
