"""What the paper reports, as data: the reference values the CLI, the report and the dashboard set beside
this model's results (MODEL-NOTES section 5; the paper's text in ``shared/paper`` of the steering repo).

Nothing here is computed; every sentence about this model's own results is made from the run it describes.
"""

from __future__ import annotations

FIRST_NATURAL_HZ = 85.0  # "the first natural frequency", from its 1593 rpm (VC) and 5100 rpm (1X) peaks
F_VC_HZ_4200_RPM = 224.0  # 70 Hz x B_N = 3.2
B_N = 3.2
VC_PEAK_RPM = 1593.0  # Fig. 8
UNBALANCE_PEAK_RPM = 5100.0  # Fig. 8
HINGED_REFERENCE_RPM = 5294.0  # the cited reference with hinged ends (88.23 Hz)

#: Table 1, read with f_vc = 224 Hz: f_base -> [(frequency Hz, relation)]
TABLE1 = {
    80: [(80.0, "f_base"), (368.0, "2 f_vc - f_base"), (224.0, "f_vc")],
    100: [
        (24.3, "f_vc - 2 f_base"),
        (75.9, "3 f_base - f_vc"),
        (100.0, "f_base"),
        (124.1, "f_vc - f_base"),
        (200.0, "2 f_base"),
        (224.0, "f_vc"),
        (300.0, "3 f_base"),
        (324.0, "f_vc + f_base"),
    ],
    128: [(96.7, "f_vc - f_base"), (128.0, "f_base"), (224.0, "f_vc"), (351.4, "f_vc + f_base"), (448.0, "2 f_vc")],
}

#: what each figure of the paper shows, in its own terms
CLAIMS = {
    "modes": "first natural frequency 85 Hz (from the 1593 rpm VC and 5100 rpm unbalance peaks, ratio 3.2); "
    "no stability analysis.",
    "fig6": "periodic X waveform with N small ripples per period; spectrum shows f_vc and its harmonics.",
    "fig7": "without the ring the system stays subcritical (amplitude grows with speed); with the ring it passes a "
    "critical speed with a large peak; a larger eta lowers the peak and raises the critical speed.",
    "fig8": "peaks at 1593 rpm (VC resonance) and 5100 rpm (unbalance), ratio B_N = 3.2; the cited hinged-end "
    "reference has 5294 rpm (88.23 Hz).",
    "fig9": "single ellipse at f_base = 0; Y grows with base excitation, X barely changes; near the natural "
    "frequency X is affected too and combination tones appear; at f_base = f_vc a single ellipse again.",
    "table1": "tones at |m f_base +- n f_vc| (f_vc = 224 Hz); see each table below.",
    "fig10": "three-loop, figure-eight, inverted figure-eight and inverted three-loop orbits.",
    "fig11": "rises to a maximum near the natural frequency, then falls (the ring isolates); larger A is always "
    "higher.",
    "fig12_13": "amplitude grows with A, the orbit's shape barely changes; the f_base line grows with A, the f_vc "
    "lines do not.",
    "fig14": "linear in A at 10, 40, 100, 112, 140, 224 Hz; slopes largest below the natural frequency.",
    "stability": "no stability analysis; every base-excitation case is drawn as a bounded (periodic, quasi-periodic "
    "or 'chaotic') response, at an unstated rotor damping.",
}


def table1_text(f_base: int) -> str:
    return ", ".join(f"{f:g} ({rel})" for f, rel in TABLE1[f_base])
