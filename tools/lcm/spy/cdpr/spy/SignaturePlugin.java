// lcm-spy's view of the cdpr programs' signatures (host/auth/identity.hpp): on a channel whose type
// is signed (NONCE, EVENTS, PLAN), "Check signatures" counts each message as cdpr-command and
// tools/lcm/lcm_log.py count it: signed by the controller (Ed25519 under its identity: $CDPR_CONTROLLER,
// a FILE.pub or ed25519:HEX, set by tools/lcm/lcm-spy.sh --controller), unsigned, or not signed by it
// (forged, altered, another controller's). Java 17's own Ed25519: no cryptography of our own.
// Also a program: SignaturePlugin --controller PUB --log LOG prints the counts of a log per channel,
// as lcm_log.py --summary --controller does (the tests compare the two).
package cdpr.spy;

import java.awt.event.ActionEvent;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.security.KeyFactory;
import java.security.PublicKey;
import java.security.Signature;
import java.security.spec.X509EncodedKeySpec;
import java.util.Arrays;
import java.util.Map;
import java.util.TreeMap;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import javax.swing.JInternalFrame;
import javax.swing.JLabel;
import javax.swing.SwingUtilities;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;
import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;

public class SignaturePlugin implements SpyPlugin {
    static final byte[] DOMAIN = "cdpr-signed-v1".getBytes(StandardCharsets.US_ASCII);
    // The DER prefix of an Ed25519 public key (RFC 8410): the raw 32 bytes follow.
    static final byte[] X509_PREFIX = {0x30, 0x2a, 0x30, 0x05, 0x06, 0x03, 0x2b, 0x65, 0x70, 0x03, 0x21, 0x00};

    public boolean canHandle(long fingerprint) {
        return fingerprint == cdpr.event_t.LCM_FINGERPRINT || fingerprint == cdpr.nonce_t.LCM_FINGERPRINT
            || fingerprint == cdpr.plan_t.LCM_FINGERPRINT;
    }

    static long fingerprintOf(byte[] data) {
        long v = 0;
        for (int k = 0; k < 8 && k < data.length; ++k) v = (v << 8) | (data[k] & 0xff);
        return v;
    }

    /** The controller's public key from "ed25519:HEX", 64 hex digits, or a file "cdpr-controller ed25519 HEX". */
    public static PublicKey publicKey(String fileOrHex) throws Exception {
        String hex = fileOrHex.startsWith("ed25519:") ? fileOrHex.substring(8) : fileOrHex;
        if (!hex.matches("[0-9a-fA-F]{64}")) {
            hex = null;
            for (String line : Files.readAllLines(Paths.get(fileOrHex))) {
                String[] w = line.trim().split("\\s+");
                if (w.length == 3 && w[0].equals("cdpr-controller") && w[1].equals("ed25519")) hex = w[2];
            }
            if (hex == null) throw new IOException(fileOrHex + ": not a controller's public identity");
        }
        byte[] der = Arrays.copyOf(X509_PREFIX, X509_PREFIX.length + 32);
        for (int k = 0; k < 32; ++k) der[X509_PREFIX.length + k] = (byte) Integer.parseInt(hex.substring(2 * k, 2 * k + 2), 16);
        return KeyFactory.getInstance("Ed25519").generatePublic(new X509EncodedKeySpec(der));
    }

    /** "signed", "unsigned" or "foreign", as lcm_log.py says. */
    public static String check(PublicKey key, String channel, byte[] data) throws Exception {
        final int trailer = 3 * 8 + 64;
        if (data.length < 8 + trailer) return "foreign";
        byte[] sig = Arrays.copyOfRange(data, data.length - 64, data.length);
        boolean zero = true;
        for (byte b : sig) zero &= b == 0;
        if (zero) return "unsigned";
        byte[] name = channel.getBytes(StandardCharsets.UTF_8);
        int n = Math.min(name.length, 255);
        Signature v = Signature.getInstance("Ed25519");
        v.initVerify(key);
        v.update(DOMAIN);
        v.update((byte) n);
        v.update(name, 0, n);
        v.update(data, 0, data.length - 64);
        return v.verify(sig) ? "signed" : "foreign";
    }

    static String line(String channel, int[] c) {
        return String.format("%-24s signatures: %d signed by the controller, %d unsigned, %d not signed by it", channel,
                             c[0], c[1], c[2]);
    }

    static int index(String verdict) {
        return verdict.equals("signed") ? 0 : verdict.equals("unsigned") ? 1 : 2;
    }

    public Action getAction(JDesktopPane desktop, ChannelData cd) {
        return new AbstractAction("Check signatures") {
            public void actionPerformed(ActionEvent e) {
                JLabel label = new JLabel();
                JInternalFrame frame = new JInternalFrame(cd.name + ": signatures", true, true);
                frame.add(label);
                frame.setSize(640, 80);
                frame.setVisible(true);
                desktop.add(frame);
                String pub = System.getenv("CDPR_CONTROLLER");
                if (pub == null || pub.isEmpty()) {
                    label.setText("no controller identity: start lcm-spy.sh with --controller FILE.pub");
                    return;
                }
                try {
                    PublicKey key = publicKey(pub);
                    int[] counts = new int[3];
                    new LCM().subscribe(cd.name, new LCMSubscriber() {  // LCM_DEFAULT_URL: lcm-spy.sh's
                        public void messageReceived(LCM lcm, String channel, LCMDataInputStream ins) {
                            try {
                                byte[] data = new byte[ins.available()];
                                ins.readFully(data);
                                counts[index(check(key, channel, data))]++;
                                String text = line(channel, counts);
                                SwingUtilities.invokeLater(() -> label.setText(text));
                            } catch (Exception x) {
                                SwingUtilities.invokeLater(() -> label.setText(x.toString()));
                            }
                        }
                    });
                } catch (Exception x) {
                    label.setText(x.toString());
                }
            }
        };
    }

    public static void main(String[] args) throws Exception {
        String pub = null, log = null;
        for (int k = 0; k + 1 < args.length; k += 2) {
            if (args[k].equals("--controller")) pub = args[k + 1];
            if (args[k].equals("--log")) log = args[k + 1];
        }
        if (pub == null || log == null) {
            System.err.println("usage: SignaturePlugin --controller PUB --log LOG");
            System.exit(2);
        }
        PublicKey key = publicKey(pub);
        Map<String, int[]> counts = new TreeMap<>();
        lcm.logging.Log in = new lcm.logging.Log(log, "r");
        SignaturePlugin plugin = new SignaturePlugin();
        try {
            for (;;) {
                lcm.logging.Log.Event ev = in.readNext();
                if (!plugin.canHandle(fingerprintOf(ev.data))) continue;
                counts.computeIfAbsent(ev.channel, c -> new int[3])[index(check(key, ev.channel, ev.data))]++;
            }
        } catch (java.io.EOFException end) {
            in.close();
        }
        for (Map.Entry<String, int[]> c : counts.entrySet()) System.out.println(line(c.getKey(), c.getValue()));
    }
}
