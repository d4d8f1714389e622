#!/usr/bin/env python3
# Usage: python3 scripts/check-minilm-numpy.py ~/.cache/aerie/all-minilm-l6-v2 "some text" ...
# Needs numpy, safetensors and tokenizers (pip); produced the reference values of
# agent/tests/outdoor_language.rs::minilm_matches_an_independent_numpy_forward_pass.
# Independent all-MiniLM-L6-v2 forward in numpy (no torch): mean pooling + L2 norm.
import json, sys, numpy as np
from safetensors.numpy import load_file
from tokenizers import Tokenizer
d = sys.argv[1]
W = load_file(f"{d}/model.safetensors"); cfg = json.load(open(f"{d}/config.json"))
tok = Tokenizer.from_file(f"{d}/tokenizer.json"); tok.no_padding(); tok.no_truncation()
pre = "" if "embeddings.word_embeddings.weight" in W else "bert."
def g(n): return W[pre + n]
def ln(x, p): m = x.mean(-1, keepdims=True); v = ((x-m)**2).mean(-1, keepdims=True); return (x-m)/np.sqrt(v+1e-12)*g(p+".weight")+g(p+".bias")
def lin(x, p): return x @ g(p+".weight").T + g(p+".bias")
def gelu(x):
    from math import sqrt
    import math
    return 0.5*x*(1+np.vectorize(math.erf)(x/np.sqrt(2)))
def embed(text):
    ids = tok.encode(text).ids; n = len(ids)
    x = g("embeddings.word_embeddings.weight")[ids] + g("embeddings.position_embeddings.weight")[:n] + g("embeddings.token_type_embeddings.weight")[0]
    x = ln(x, "embeddings.LayerNorm")
    H = cfg["num_attention_heads"]; dh = cfg["hidden_size"]//H
    for l in range(cfg["num_hidden_layers"]):
        p = f"encoder.layer.{l}."
        q = lin(x, p+"attention.self.query").reshape(n,H,dh).transpose(1,0,2)
        k = lin(x, p+"attention.self.key").reshape(n,H,dh).transpose(1,0,2)
        v = lin(x, p+"attention.self.value").reshape(n,H,dh).transpose(1,0,2)
        a = q @ k.transpose(0,2,1) / np.sqrt(dh); a = np.exp(a - a.max(-1, keepdims=True)); a /= a.sum(-1, keepdims=True)
        c = (a @ v).transpose(1,0,2).reshape(n, -1)
        x = ln(x + lin(c, p+"attention.output.dense"), p+"attention.output.LayerNorm")
        h = gelu(lin(x, p+"intermediate.dense"))
        x = ln(x + lin(h, p+"output.dense"), p+"output.LayerNorm")
    m = x.mean(0); return m/np.linalg.norm(m)
for t in sys.argv[2:]:
    e = embed(t); print(t, " ".join(f"{v:.6f}" for v in e[:6]), "sum", f"{e.sum():.6f}")
