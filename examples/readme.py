import roughgas

res = roughgas.run("scenes/demo.toml", replicas=8, threads=2)
for k in ("T_tr", "R", "alpha_omega"):
    o = res.observables[k]
    print(f"{k:12s}{o['text']:15s}{o['method'][:60]}...")  # alpha: value(stat)(syst)
h = res.histogram("omega")            # h.edges, h.counts: numpy arrays
print(h)
print("mean field R =", roughgas.theory("scenes/demo.toml")["steady_state"]["R"])
try:
    roughgas.run("scenes/demo.toml", set={"collision.r": 1.5})
except ValueError as e:
    print("ValueError:", e)
