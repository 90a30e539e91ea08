# A study: every ship x trial x option variant below as ordinary identify jobs, run
# side by side, resumable, with one summary across them (docs/studies.md).
#
# Run:  shipman identify --config studies/fleet_example.yaml --out runs/fleet-example
#       shipman report runs/fleet-example
name: fleet-example
command: identify
ships:
  - ../ships/esso_190k.yaml
trials:
  - ../trials/tran2014/turning.csv
group: each                  # one job per ship and trial (joint: all trials of a ship at once)
options:
  params: Yccd,Nccd          # the rudder terms, as the Tran et al. (2014) sensitivity ranks them
  max_iterations: 20
  per_trial: false
  diagnose: false
variants:                    # each variant multiplies the jobs
  - {name: least-squares}
  - {name: robust, loss: soft_l1}
refit:                       # thresholds of a scheduled re-fit (--since)
  rmsd_increase: 0.2
  coefficient_sigma: 3.0
