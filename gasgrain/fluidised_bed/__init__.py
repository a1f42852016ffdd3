"""The paper's fluidised bed (Tables 1-3, Figs. 3-9): one scene, many runs.

For each case (a resolved diameter d, or a coarse grain d_f inside particles of
d_c = s d_f) the box is rain-filled to the fill height and settled once (cached as a
checkpoint with the contact history); every inflow velocity starts from that state.
A run couples the DEM with the gas (coupling.CoupledSimulation) for cases.duration
and samples the bed's pressure gradient every output.sample_every after
cases.sample_after (the start-up transient), as the pressure drop the bed carries
per unit of its settled height H:

    G = [(p_inlet - p_outlet) - rho_g g Y] / H      (Y the box height),

i.e. without the gas column's own weight. Once fluidised the bed expands and slugs,
but its time-mean pressure drop still carries its weight: G is what Eq. 34 (the
lift-off line at settled H) describes. Also sampled: the in-bed slope, the
least-squares slope of p over the pressure nodes between 15 % and 85 % of H (minus
rho_g g), the local gradient Ergun's law (Eq. 33) describes; in a packed bed it is
~8 % above G, whose H includes the loose top layer. And the walls' share: the
vertical load of the particles on all six walls, averaged over every gas step of a
sample interval, as a fraction of the bed weight: positive where the expanded bed
presses on the lid, negative where side-wall friction or the floor carries part of
the weight; Eq. 34 assumes zero. And the vertical velocity of the particles' centre of
mass, whose change over the samples is the bed's inertia: the momentum balance over
the sampled window reads Delta p A = W + wall loads + M dv/dt. A lifting bed rises
and falls back as one plug for the first few tenths of a second, so a short run's
window sees it decelerate and its mean G falls short of the weight by that much.
Walls: the box's six faces hold the particles in (vessel.top = "lid"), or five with
an open top, through which particles leave and are counted ("open"); the gas enters uniformly through the base, leaves through the top, and sees no-slip
(weakly imposed) or slip side walls.

The study's parts: settling (the box, the contact law, the settled bed per case),
run (one inflow, run as a bed scene: gasgrain.bed), results (what a run records);
gasgrain.cases names the cases and runs, gasgrain.study runs them all.
"""

from gasgrain.fluidised_bed.results import RunResult, result_from_json, result_json
from gasgrain.fluidised_bed.run import (bed_scene, coupled_start, gas_step_and_hold,
                                        particle_kinds, run_inflow)
from gasgrain.fluidised_bed.settling import (contact_law, dem_dt, load_settled,
                                             new_simulation, save_settled, settled_bed,
                                             settled_path)

__all__ = ["RunResult", "bed_scene", "contact_law", "coupled_start", "dem_dt",
           "gas_step_and_hold", "load_settled", "new_simulation", "particle_kinds",
           "result_from_json", "result_json", "run_inflow", "save_settled", "settled_bed",
           "settled_path"]
